"""Forward Dynamic Estimator: an MLP (64, 64, 3) from the 11 push features to (dx, dy, dyaw).

Inputs are `push_perception.geometry.fde_features` rows (metres); outputs are the VCOM change
(m, table frame) and the yaw change (rad). Input and output mean/std of the training set are
buffers, so a saved state_dict is self-contained; `forward` takes and returns physical units.
"""
from __future__ import annotations

import numpy as np
import torch
from torch import nn

from push_perception.transforms import wrap_angle

N_FEATURES = 11


class FDE(nn.Module):
    def __init__(self, hidden: int = 64):
        super().__init__()
        self.net = nn.Sequential(nn.Linear(N_FEATURES, hidden), nn.ReLU(),
                                 nn.Linear(hidden, hidden), nn.ReLU(), nn.Linear(hidden, 3))
        self.register_buffer('in_mean', torch.zeros(N_FEATURES))
        self.register_buffer('in_std', torch.ones(N_FEATURES))
        self.register_buffer('out_mean', torch.zeros(3))
        self.register_buffer('out_std', torch.ones(3))

    def set_normalisation(self, features: np.ndarray, deltas: np.ndarray) -> None:
        """Mean/std of training features (N, 11) and deltas (N, 3); std floored at 1e-6."""
        for name, data in (('in', features), ('out', deltas)):
            data = torch.as_tensor(np.asarray(data), dtype=torch.float32)
            getattr(self, f'{name}_mean').copy_(data.mean(0))
            getattr(self, f'{name}_std').copy_(data.std(0).clamp_min(1e-6))

    def forward_normalised(self, features: torch.Tensor) -> torch.Tensor:
        return self.net((features - self.in_mean) / self.in_std)

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        """(B, 11) features -> (B, 3) predicted (dx, dy, dyaw) in m, m, rad."""
        return self.forward_normalised(features) * self.out_std + self.out_mean

    def loss(self, features: torch.Tensor, deltas: torch.Tensor) -> torch.Tensor:
        """MSE in the normalised output space (so metres and radians weigh alike)."""
        target = (deltas - self.out_mean) / self.out_std
        return nn.functional.mse_loss(self.forward_normalised(features), target)


def dataset_features(ds, steps: np.ndarray) -> np.ndarray:
    """(K, 11) FDE features of dataset steps (K, 2) (sequence, step), with the true PCOM."""
    from push_perception.geometry import fde_features
    s, t = steps[:, 0], steps[:, 1]
    return fde_features(ds['action'][s, t, 2:], ds['contact'][s, t], ds['normal'][s, t],
                        ds['vcom'][s, t], ds['pcom'][s, t], ds['area'][s, t]).astype(np.float32)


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
