"""Coarse Action Predictor: a mixture of C diagonal Gaussians over the push (x_s, y_s, x_e, y_e).

Inputs: the current crop and the next (sub-goal) crop, both centred at the current VCOM, each
through the frozen residual MaskEncoder, and the PCOM relative to the VCOM. The action is relative
to the VCOM too; inside the module everything is in cm. Loss: negative log-likelihood, eq. (3).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import torch
from torch import nn

from push_planner.models.encoder import MaskEncoder, tile_masks

CM = 100.0
ACTION_DIM = 4


class Mixture(NamedTuple):
    """Mixture parameters; mu and sigma in cm."""
    log_pi: torch.Tensor  # (B, C)
    mu: torch.Tensor  # (B, C, 4)
    sigma: torch.Tensor  # (B, C, 4)

    @property
    def weights(self) -> torch.Tensor:
        return self[0].exp()


class CAP(nn.Module):
    def __init__(self, width: int = 16, code: int = 128, components: int = 5, hidden: int = 256):
        super().__init__()
        self.components = components
        self.encoder = MaskEncoder(width, code)
        self.encoder.requires_grad_(False)
        self.head = nn.Sequential(
            nn.Linear(2 * code + 2, hidden), nn.ReLU(), nn.Linear(hidden, hidden), nn.ReLU(),
            nn.Linear(hidden, components * (1 + 2 * ACTION_DIM)))

    def train(self, mode: bool = True) -> 'CAP':
        """The encoder stays frozen in eval mode (BatchNorm statistics fixed)."""
        super().train(mode)
        self.encoder.eval()
        return self

    @torch.no_grad()
    def encode(self, masks: torch.Tensor) -> torch.Tensor:
        """(B, 64, 64) masks -> (B, code) frozen features."""
        return self.encoder(tile_masks(masks))

    def mixture(self, f_crop: torch.Tensor, f_goal: torch.Tensor,
                pcom_rel: torch.Tensor) -> Mixture:
        """Features (B, code) x2 and PCOM - VCOM (B, 2) in metres -> the action mixture."""
        out = self.head(torch.cat([f_crop, f_goal, pcom_rel * CM], -1))
        c, d = self.components, ACTION_DIM
        log_pi = torch.log_softmax(out[:, :c], -1)
        mu = out[:, c:c + c * d].view(-1, c, d)
        log_sigma = 3.0 * torch.tanh(out[:, c + c * d:].view(-1, c, d) / 3.0)
        return Mixture(log_pi, mu, log_sigma.exp())

    def forward(self, crop, goal_crop, pcom_rel) -> Mixture:
        return self.mixture(self.encode(crop), self.encode(goal_crop), pcom_rel)

    @staticmethod
    def nll(mix: Mixture, action_rel: torch.Tensor) -> torch.Tensor:
        """(B,) -log p(action - VCOM), density over cm^4; action_rel (B, 4) in metres."""
        log_pi, mu, sigma = mix
        z = (action_rel[:, None, :] * CM - mu) / sigma
        log_n = -0.5 * z.pow(2) - sigma.log() - 0.5 * math.log(2 * math.pi)
        return -torch.logsumexp(log_pi + log_n.sum(-1), -1)

    @torch.no_grad()
    def sample_from_features(self, f_crop, f_goal, pcom_rel, n: int,
                             generator: torch.Generator | None = None) -> np.ndarray:
        """(n, 4) actions (start, end) relative to the VCOM in metres, for one input (batch 1)."""
        log_pi, mu, sigma = self.mixture(f_crop, f_goal, pcom_rel)
        k = torch.multinomial(log_pi[0].exp(), n, replacement=True, generator=generator)
        eps = torch.randn(n, ACTION_DIM, generator=generator)
        return ((mu[0, k] + sigma[0, k] * eps) / CM).numpy()

    @torch.inference_mode()
    def sample(self, crop, goal_crop, pcom_rel, n: int,
               generator: torch.Generator | None = None) -> np.ndarray:
        """crop, goal_crop (64, 64) centred at the VCOM, pcom_rel (2,) m -> (n, 4) m actions
        (x_s, y_s, x_e, y_e) relative to the VCOM."""
        masks = torch.as_tensor(np.stack([crop, goal_crop]).astype(np.float32))
        feats = self.encoder.frozen(masks)
        pcom = torch.as_tensor(np.asarray(pcom_rel, np.float32))[None]
        return self.sample_from_features(feats[:1], feats[1:], pcom, n, generator)


def uniform_nll(actions_rel: np.ndarray, low: np.ndarray, high: np.ndarray) -> float:
    """-log density (cm^4) of a uniform over the box [low, high] (m) per action coordinate;
    inf if an action lies outside."""
    inside = np.all((actions_rel >= low) & (actions_rel <= high), axis=1)
    return float(np.sum(np.log((high - low) * CM))) if inside.all() else float('inf')


def dataset_targets(ds, steps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(PCOM - VCOM (K, 2), action - VCOM (K, 4)) in metres for dataset steps (K, 2)."""
    s, t = steps[:, 0], steps[:, 1]
    vcom = ds['vcom'][s, t]
    return ds['pcom'][s, t] - vcom, ds['action'][s, t] - np.tile(vcom, 2)


def encode_steps(encoder_fn, ds, steps: np.ndarray, batch_size: int = 512):
    """(features of crop (K, code), features of crop_next (K, code)) via encoder_fn per batch."""
    out = {'crop': [], 'crop_next': []}
    for i in range(0, len(steps), batch_size):
        s, t = steps[i:i + batch_size, 0], steps[i:i + batch_size, 1]
        for key in out:
            out[key].append(encoder_fn(torch.as_tensor(ds.crops(key, s, t))))
    return torch.cat(out['crop']), torch.cat(out['crop_next'])


def load_cap(path) -> CAP:
    """CAP (encoder included) from models/cap.pt (+ cap.json), in eval mode."""
    from push_planner.models.weights import load_model
    return load_model(CAP, path)
