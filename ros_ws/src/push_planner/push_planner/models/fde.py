"""Forward Dynamic Estimator: an MLP (64, 64, 3) from the push features to (dx, dy, dyaw).

Inputs are `push_perception.geometry.fde_features` rows (metres, table frame); outputs are the
VCOM change (m, table frame) and the yaw change (rad). Input and output mean/std of the training
set are buffers, so a saved state_dict is self-contained; `forward` takes and returns physical
units. `frame` says where the network works:
- 'table' (the shipped weights): on the 11 features as they are, so it has to learn from data
  that turning a push turns its outcome with it;
- 'push': on the 9 features that remain in the push's own frame (x along the push, from the first
  contact toward the end; the table position of the VCOM dropped), its (dx, dy) turned back to the
  table. A push and its outcome, turned together, are then the same example, and the prediction
  turns with the push exactly.
`shape_samples` > 0 appends that many columns to the features: the object's outline profile read
from the push direction (`push_perception.shape_profile.push_frame_samples`), in both frames
already relative to the push (models/shape_fde: tried, not adopted; the planner refuses such an
FDE, `stage2.check_fde`, and only the model benches and training read them).
"""
from __future__ import annotations

import numpy as np
import torch
from torch import nn

from push_perception.transforms import wrap_angle

N_FEATURES = 11
N_PUSH_FEATURES = 9
FRAMES = ('table', 'push')


def _into(u: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """(B, 2) vectors v in the frame whose x axis is the unit vector u (B, 2)."""
    return torch.stack([u[:, 0] * v[:, 0] + u[:, 1] * v[:, 1], u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]], 1)


def _out_of(u: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """(B, 2) vectors v given in the frame of u, back in the table frame."""
    return torch.stack([u[:, 0] * v[:, 0] - u[:, 1] * v[:, 1], u[:, 1] * v[:, 0] + u[:, 0] * v[:, 1]], 1)


class FDE(nn.Module):
    def __init__(self, hidden: int = 64, frame: str = 'table', shape_samples: int = 0):
        super().__init__()
        if frame not in FRAMES:
            raise ValueError(f'frame must be one of {FRAMES}, got {frame!r}')
        if shape_samples < 0:
            raise ValueError(f'shape_samples must be non-negative, got {shape_samples}')
        self.frame, self.shape_samples = frame, int(shape_samples)
        n_in = (N_FEATURES if frame == 'table' else N_PUSH_FEATURES) + self.shape_samples
        self.net = nn.Sequential(nn.Linear(n_in, hidden), nn.ReLU(),
                                 nn.Linear(hidden, hidden), nn.ReLU(), nn.Linear(hidden, 3))
        self.register_buffer('in_mean', torch.zeros(n_in))
        self.register_buffer('in_std', torch.ones(n_in))
        self.register_buffer('out_mean', torch.zeros(3))
        self.register_buffer('out_std', torch.ones(3))

    def _direction(self, features: torch.Tensor) -> torch.Tensor:
        """(B, 2) unit push directions: from the first contact toward the end."""
        d = features[:, 0:2] - features[:, 2:4]
        return d / d.norm(dim=1, keepdim=True).clamp_min(1e-9)

    def inputs(self, features: torch.Tensor) -> torch.Tensor:
        """(B, 11 + shape_samples) features -> the network's inputs (unnormalised): themselves, or
        in the push frame."""
        if self.frame == 'table':
            return features
        u = self._direction(features)
        return torch.cat([_into(u, features[:, a:a + 2]) for a in (0, 2, 4, 8)] + [features[:, 10:]], 1)

    def targets(self, features: torch.Tensor, deltas: torch.Tensor) -> torch.Tensor:
        """(B, 3) table-frame deltas -> the network's targets (unnormalised)."""
        if self.frame == 'table':
            return deltas
        return torch.cat([_into(self._direction(features), deltas[:, :2]), deltas[:, 2:]], 1)

    def set_normalisation(self, features: np.ndarray, deltas: np.ndarray) -> None:
        """Mean/std of the network's inputs and targets over training features (N, 11) and deltas
        (N, 3); std floored at 1e-6."""
        x = torch.as_tensor(np.asarray(features), dtype=torch.float32)
        y = torch.as_tensor(np.asarray(deltas), dtype=torch.float32)
        for name, data in (('in', self.inputs(x)), ('out', self.targets(x, y))):
            getattr(self, f'{name}_mean').copy_(data.mean(0))
            getattr(self, f'{name}_std').copy_(data.std(0).clamp_min(1e-6))

    def forward_normalised(self, features: torch.Tensor) -> torch.Tensor:
        """(B, 11) features -> the network's normalised outputs (in its frame)."""
        return self.net((self.inputs(features) - self.in_mean) / self.in_std)

    def _to_table(self, features: torch.Tensor, normalised: torch.Tensor) -> torch.Tensor:
        """(B, 3) normalised network outputs -> (dx, dy, dyaw) in m, m, rad (table frame)."""
        out = normalised * self.out_std + self.out_mean
        if self.frame == 'table':
            return out
        return torch.cat([_out_of(self._direction(features), out[:, :2]), out[:, 2:]], 1)

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        """(B, 11) features -> (B, 3) predicted (dx, dy, dyaw) in m, m, rad (table frame)."""
        return self._to_table(features, self.forward_normalised(features))

    def mean_prediction(self, features: torch.Tensor) -> torch.Tensor:
        """(B, 3) the training set's mean outcome in the network's frame, in the table frame: a
        constant for 'table', the mean outcome turned with each push for 'push'."""
        return self._to_table(features, torch.zeros(len(features), 3))

    def loss(self, features: torch.Tensor, deltas: torch.Tensor) -> torch.Tensor:
        """MSE in the normalised output space (so metres and radians weigh alike)."""
        target = (self.targets(features, deltas) - self.out_mean) / self.out_std
        return nn.functional.mse_loss(self.forward_normalised(features), target)


def with_shape_samples(features: np.ndarray, profiles, k: int) -> np.ndarray:
    """(N, 11) features with k outline-profile samples appended, read from each push's direction
    (end - contact) on profiles (N, BINS) or one (BINS,)."""
    from push_perception.shape_profile import push_frame_samples
    return np.concatenate([features, push_frame_samples(profiles, features[:, 0:2] - features[:, 2:4], k)], 1)


def dataset_features(ds, steps: np.ndarray, shape_samples: int = 0, chunk: int = 20000) -> np.ndarray:
    """(K, 11 + shape_samples) FDE features of dataset steps (K, 2) (sequence, step), with the true
    PCOM; the shape samples from each step's crop."""
    from push_perception.geometry import fde_features
    from push_perception.shape_profile import crop_profiles
    s, t = steps[:, 0], steps[:, 1]
    feats = fde_features(ds['action'][s, t, 2:], ds['contact'][s, t], ds['normal'][s, t],
                         ds['vcom'][s, t], ds['pcom'][s, t], ds['area'][s, t]).astype(np.float32)
    if not shape_samples:
        return feats
    return np.concatenate([with_shape_samples(feats[i:i + chunk],
                                              crop_profiles(ds.crops('crop', s[i:i + chunk], t[i:i + chunk])),
                                              shape_samples)
                           for i in range(0, len(steps), chunk)])


def delta_errors(predicted: np.ndarray, true: np.ndarray) -> dict:
    """MAE and RMSE per component: dx, dy in mm, dyaw in degrees (yaw difference wrapped)."""
    diff = np.asarray(predicted, float) - np.asarray(true, float)
    diff[:, 2] = wrap_angle(diff[:, 2])
    diff *= np.array([1000.0, 1000.0, 180.0 / np.pi])
    out = {}
    for i, name in enumerate(('dx_mm', 'dy_mm', 'dyaw_deg')):
        out[f'mae_{name}'] = float(np.abs(diff[:, i]).mean())
        out[f'rmse_{name}'] = float(np.sqrt((diff[:, i] ** 2).mean()))
    return out


def load_fde(path) -> FDE:
    """FDE from models/fde.pt (+ fde.json), in eval mode."""
    from push_planner.models.weights import load_model
    return load_model(FDE, path)
