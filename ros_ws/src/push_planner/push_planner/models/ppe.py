"""Physical Property Estimator: an LSTM (64, 64) + FC (32, 2) that tracks the PCOM over pushes.

Per step input: a small conv code of (crop, crop_next, crop_next - crop), both crops centred at
the VCOM before the push, concatenated with the push relative to that VCOM (start, end), the VCOM
displacement, the contact relative to the VCOM (all in cm) and the contact's outward normal.
Output: the PCOM after the step relative to the VCOM after the step, table frame (cm inside the
module, metres outside). Loss: the paper's weighted MSE, equation (4).
"""
from __future__ import annotations

import numpy as np
import torch
from torch import nn

CM = 100.0
N_STEP_FEATURES = 10


def step_features(action, vcom, vcom_next, contact, normal) -> np.ndarray:
    """(..., 10) float32: start, end, vcom_next, contact minus vcom (cm), then the normal."""
    action, vcom = np.asarray(action, np.float32), np.asarray(vcom, np.float32)
    rel = [action[..., :2] - vcom, action[..., 2:] - vcom, np.asarray(vcom_next) - vcom,
           np.asarray(contact) - vcom]
    return np.concatenate([r * CM for r in rel] + [np.asarray(normal)], -1).astype(np.float32)


def sequence_weights(mask: torch.Tensor) -> torch.Tensor:
    """Equation (4)'s alpha_t / T per sequence: (B, T) bool mask of real steps -> (B, T) float.

    alpha_t = t / sum_{t=1..T_s} t over the T_s real steps (so alpha sums to 1), then divided by
    T_s as in L = 1/T sum_t alpha_t err_t; padding gets weight 0.
    """
    mask = mask.float()
    t = torch.cumsum(mask, dim=1) * mask
    n = mask.sum(1, keepdim=True).clamp_min(1)
    return t / (n * (n + 1) / 2) / n


def weighted_mse(pred: torch.Tensor, target: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Equation (4) averaged over the batch; err_t is the squared PCOM error (cm^2, x + y)."""
    err = (pred - target).pow(2).sum(-1)
    return (sequence_weights(mask) * err).sum(1).mean()


class PPE(nn.Module):
    def __init__(self, code: int = 32, hidden: int = 64, fc: int = 32):
        super().__init__()
        self.conv = nn.Sequential(
            nn.Conv2d(3, 8, 5, stride=2, padding=2), nn.ReLU(),
            nn.Conv2d(8, 16, 3, stride=2, padding=1), nn.ReLU(),
            nn.Conv2d(16, 16, 3, stride=2, padding=1), nn.ReLU(),
            nn.Conv2d(16, 16, 3, stride=2, padding=1), nn.ReLU(),
            nn.Flatten(), nn.Linear(16 * 4 * 4, code), nn.ReLU())
        self.lstm = nn.LSTM(code + N_STEP_FEATURES, hidden, num_layers=2, batch_first=True)
        self.head = nn.Sequential(nn.Linear(hidden, fc), nn.ReLU(), nn.Linear(fc, 2))

    def forward(self, crop: torch.Tensor, crop_next: torch.Tensor, feats: torch.Tensor,
                state=None) -> tuple[torch.Tensor, tuple]:
        """crop, crop_next (B, T, 64, 64) {0,1}, feats (B, T, 10) -> (PCOM - VCOM_next in cm
        (B, T, 2), (h, c))."""
        b, t = crop.shape[:2]
        a, n = crop.float(), crop_next.float()
        images = torch.stack([a, n, n - a], dim=2).flatten(0, 1)
        code = self.conv(images).view(b, t, -1)
        out, state = self.lstm(torch.cat([code, feats], -1), state)
        return self.head(out), state


def dataset_batch(ds, idx: np.ndarray, device: str = 'cpu'):
    """(crop, crop_next (B, T, 64, 64), feats (B, T, 10), target PCOM - VCOM_next in cm (B, T, 2),
    mask (B, T)) tensors for sequences idx of a PushDataset."""
    a = ds.arrays
    feats = step_features(a['action'][idx], a['vcom'][idx], a['vcom_next'][idx],
                          a['contact'][idx], a['normal'][idx])
    target = (a['pcom_next'][idx] - a['vcom_next'][idx]) * CM
    tensors = (ds.crops('crop', idx), ds.crops('crop_next', idx), feats, target,
               ds.step_mask()[idx])
    return tuple(torch.as_tensor(np.asarray(x)).to(device) for x in tensors)


@torch.no_grad()
def errors_by_step(model: PPE, ds, batch_size: int = 256) -> dict:
    """Mean PCOM error (mm) after push t = 1..8 over the sequences of ds: the PPE's and the
    baseline's (PCOM = VCOM after the push), with the number of sequences reaching each t."""
    model.eval()
    sums, base, count = np.zeros(8), np.zeros(8), np.zeros(8)
    for i in range(0, len(ds), batch_size):
        idx = np.arange(i, min(i + batch_size, len(ds)))
        crop, crop_next, feats, target, mask = dataset_batch(ds, idx)
        pred, _ = model(crop, crop_next, feats)
        m = mask.numpy()
        sums += np.where(m, (pred - target).norm(dim=-1).numpy(), 0).sum(0)
        base += np.where(m, target.norm(dim=-1).numpy(), 0).sum(0)
        count += m.sum(0)
    with np.errstate(invalid='ignore', divide='ignore'):
        return {'ppe_pcom_error_mm': (sums / count * 10).tolist(),
                'vcom_pcom_error_mm': (base / count * 10).tolist(),
                'count': count.astype(int).tolist()}


class PpeTracker:
    """Streaming PCOM estimate for the PPE node: one `update` per executed push."""

    def __init__(self, model: PPE):
        self.model = model.eval()
        self.reset()

    def reset(self) -> None:
        """Forget the pushes so far (new object or episode)."""
        self._state = None
        self._offset = np.zeros(2)
        self.steps = 0

    def estimate(self, vcom) -> np.ndarray:
        """(2,) PCOM (table frame) of the object whose VCOM is now `vcom`; vcom before any push."""
        return np.asarray(vcom, float) + self._offset

    @torch.no_grad()
    def update(self, crop, crop_next, action, vcom, vcom_next, contact, normal) -> np.ndarray:
        """Feeds one push (crops (64, 64) centred at `vcom`; action (4,) start, end; table metres)
        and returns the PCOM estimate after it, (2,) table frame."""
        feats = torch.from_numpy(step_features(action, vcom, vcom_next, contact, normal))
        a = torch.as_tensor(np.asarray(crop, np.float32))[None, None]
        n = torch.as_tensor(np.asarray(crop_next, np.float32))[None, None]
        out, self._state = self.model(a, n, feats[None, None], self._state)
        self._offset = out[0, 0].double().numpy() / CM
        self.steps += 1
        return self.estimate(vcom_next)


def load_ppe(path) -> PPE:
    """PPE from models/ppe.pt (+ ppe.json), in eval mode."""
    from push_planner.models.weights import load_model
    return load_model(PPE, path)
