"""Physical Property Estimator: an LSTM (64, 64) + FC (32, 2) that tracks the PCOM over pushes.

Per step input: a small conv code of (crop, crop_next, crop_next - crop), both crops centred at
the VCOM before the push, concatenated with the push relative to that VCOM (start, end), the VCOM
displacement, the contact relative to the VCOM (all in cm) and the contact's outward normal.
Output: the PCOM after the step relative to the VCOM after the step, table frame (cm inside the
module, metres outside). Loss: the paper's weighted MSE, equation (4).

Its own uncertainty: a second head on the same LSTM output gives log sigma of an isotropic 2-D
Gaussian around the estimate (sigma per axis, cm), trained afterwards with the estimate frozen
(`train_ppe_spread`, negative log-likelihood of the estimate's errors); before the first push the
spread is `spread_prior`, the training data's RMS distance of the PCOM from the VCOM per axis.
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


def spread_nll(log_sigma: torch.Tensor, squared_error: torch.Tensor) -> torch.Tensor:
    """Mean negative log-likelihood (up to a constant) of errors with squared norms (K,) under
    isotropic 2-D Gaussians of per-axis log sigma (K,), both in cm units."""
    return (2 * log_sigma + 0.5 * squared_error * torch.exp(-2 * log_sigma)).mean()


class PPE(nn.Module):
    def __init__(self, code: int = 32, hidden: int = 64, fc: int = 32, spread_fc: int = 16):
        super().__init__()
        self.conv = nn.Sequential(
            nn.Conv2d(3, 8, 5, stride=2, padding=2), nn.ReLU(),
            nn.Conv2d(8, 16, 3, stride=2, padding=1), nn.ReLU(),
            nn.Conv2d(16, 16, 3, stride=2, padding=1), nn.ReLU(),
            nn.Conv2d(16, 16, 3, stride=2, padding=1), nn.ReLU(),
            nn.Flatten(), nn.Linear(16 * 4 * 4, code), nn.ReLU())
        self.lstm = nn.LSTM(code + N_STEP_FEATURES, hidden, num_layers=2, batch_first=True)
        self.head = nn.Sequential(nn.Linear(hidden, fc), nn.ReLU(), nn.Linear(fc, 2))
        self.spread = nn.Sequential(nn.Linear(hidden, spread_fc), nn.ReLU(), nn.Linear(spread_fc, 1))
        self.register_buffer('spread_prior', torch.tensor(1.0))   # cm, set by train_ppe_spread

    def encode(self, crop: torch.Tensor, crop_next: torch.Tensor, feats: torch.Tensor,
               state=None) -> tuple[torch.Tensor, tuple]:
        """crop, crop_next (B, T, 64, 64) {0,1}, feats (B, T, 10) -> (LSTM output (B, T, hidden),
        (h, c))."""
        b, t = crop.shape[:2]
        a, n = crop.float(), crop_next.float()
        images = torch.stack([a, n, n - a], dim=2).flatten(0, 1)
        code = self.conv(images).view(b, t, -1)
        return self.lstm(torch.cat([code, feats], -1), state)

    def forward(self, crop: torch.Tensor, crop_next: torch.Tensor, feats: torch.Tensor,
                state=None) -> tuple[torch.Tensor, tuple]:
        """crop, crop_next (B, T, 64, 64) {0,1}, feats (B, T, 10) -> (PCOM - VCOM_next in cm
        (B, T, 2), (h, c))."""
        out, state = self.encode(crop, crop_next, feats, state)
        return self.head(out), state

    def log_spread(self, out: torch.Tensor) -> torch.Tensor:
        """LSTM outputs (..., hidden) -> (...) log sigma (cm) of the estimate's error per axis."""
        return 3.0 * torch.tanh(self.spread(out)[..., 0] / 3.0)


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


@torch.no_grad()
def step_outputs(model: PPE, ds, batch_size: int = 256) -> tuple[torch.Tensor, torch.Tensor, np.ndarray]:
    """(LSTM outputs (K, hidden), squared estimate errors (K,) in cm^2, push index t (K,) from 1)
    of every real step of the sequences of ds."""
    model.eval()
    outs, errs, steps = [], [], []
    for i in range(0, len(ds), batch_size):
        idx = np.arange(i, min(i + batch_size, len(ds)))
        crop, crop_next, feats, target, mask = dataset_batch(ds, idx)
        out, _ = model.encode(crop, crop_next, feats)
        outs.append(out[mask])
        errs.append((model.head(out) - target).pow(2).sum(-1)[mask])
        steps.append(np.nonzero(mask.numpy())[1] + 1)
    return torch.cat(outs), torch.cat(errs), np.concatenate(steps)


@torch.no_grad()
def spread_calibration(model: PPE, ds) -> dict:
    """How well the PPE's own sigma describes its errors on ds: the fraction of steps whose error
    lies within 1 and 2 sigma (0.393 and 0.865 for a calibrated isotropic 2-D Gaussian), the
    NLL per step under the head's sigma and under the best constant sigma for these very errors
    (a baseline fitted on the test data: the head must beat it by using the input), and by push
    t = 1..8 the mean sigma and the RMS error per axis (mm)."""
    out, err2, t = step_outputs(model, ds)
    log_sigma = model.log_spread(out)
    sigma = torch.exp(log_sigma)
    ratio = (err2.sqrt() / sigma).numpy()
    constant = 0.5 * torch.log(err2.mean() / 2)            # the MLE of a constant log sigma
    by_step = [(t == k) for k in range(1, 9)]
    return {'within_1_sigma': float(np.mean(ratio <= 1)), 'within_2_sigma': float(np.mean(ratio <= 2)),
            'nll': float(spread_nll(log_sigma, err2)),
            'nll_constant_sigma': float(spread_nll(constant.expand_as(err2), err2)),
            'sigma_mm': [float(10 * sigma[torch.from_numpy(m)].mean()) if m.any() else None for m in by_step],
            'rms_error_per_axis_mm': [float(10 * np.sqrt(err2.numpy()[m].mean() / 2)) if m.any() else None
                                      for m in by_step],
            'steps': int(len(t))}


class PpeTracker:
    """Streaming PCOM estimate for the PPE node: one `update` per executed push."""

    def __init__(self, model: PPE):
        self.model = model.eval()
        self.reset()

    def reset(self) -> None:
        """Forget the pushes so far (new object or episode)."""
        self._state = None
        self._offset = np.zeros(2)
        self.std = float(self.model.spread_prior) / CM   # m per axis: the estimate's own spread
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
        out, self._state = self.model.encode(a, n, feats[None, None], self._state)
        self._offset = self.model.head(out)[0, 0].double().numpy() / CM
        self.std = float(torch.exp(self.model.log_spread(out[0, 0]))) / CM
        self.steps += 1
        return self.estimate(vcom_next)


def load_ppe(path) -> PPE:
    """PPE from models/ppe.pt (+ ppe.json), in eval mode."""
    from push_planner.models.weights import load_model
    return load_model(PPE, path)
