"""What this episode's pushes did, kept in the object's frame, to correct the forward model near them.

The FDE predicts from a few contact features and a PCOM estimate; where it is wrong for the object
at hand it is wrong the same way every time the same push is tried again, and a planner that trusts
it repeats the push (a turn that does not come, a position that drifts back). But a rigid object
answers the same push, made at the same contact point in the same direction in its own frame, with
the same change in its own frame. So after every push the planner stores, in the object's frame
(origin the VCOM, axes turned by the tracked yaw), the contact point, the push direction and the
residual (observed change minus the prediction the planner acted on, which the memory had already
corrected). A new push's prediction is corrected by the kernel-weighted mean residual of the
stored pushes near it:

    corrected = predicted + sum_i(w_i r_i) / (prior + sum_i w_i),
    w_i = exp(-|c - c_i|^2 / (2 contact_scale^2) - angle(u, u_i)^2 / (2 angle_scale^2)),

so a push far from every stored one keeps the FDE's prediction, and one repeated exactly moves
toward what it did (`prior` is the weight of the model itself): halfway, as the residuals are taken
against corrected predictions (docs/ARCHITECTURE.md, "Push memory", has the measured alternative).
Residuals are rotated back into the table frame at the current yaw. A memory lives for one episode.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class MemoryConfig:
    contact_scale: float = 0.01          # m: contact points this far apart weigh exp(-1/2)
    angle_scale_deg: float = 35.0        # push directions this far apart weigh exp(-1/2) (validation:
                                         # fewer pushes than 20, as many as 50)
    prior: float = 0.5                   # the model's own weight against the stored residuals
    size: int = 64                       # pushes kept (the oldest are dropped)


def _rotate(v: np.ndarray, yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return v @ np.array([[c, s], [-s, c]])


class PushMemory:
    """Object-frame residuals of the forward model for the pushes of one episode."""

    def __init__(self, config: MemoryConfig | None = None):
        self.config = config or MemoryConfig()
        self._contacts = np.zeros((0, 2))
        self._directions = np.zeros((0, 2))
        self._residuals = np.zeros((0, 3))
        self._weights = np.zeros(0)

    def __len__(self) -> int:
        return len(self._contacts)

    def add(self, contact, direction, vcom, yaw: float, predicted, observed, weight: float = 1.0) -> None:
        """One push made at `contact` along `direction` (table frame) on the object at (vcom, yaw):
        the model had `predicted` (dx, dy, dyaw), the masks showed `observed`; its kernel weights
        are multiplied by `weight` (a short push's residual, scaled up to the full length, is
        that much noisier: planning/short_pushes.py)."""
        predicted, observed = np.asarray(predicted, float), np.asarray(observed, float)
        if not (np.all(np.isfinite(predicted)) and np.all(np.isfinite(observed))):
            return
        u = np.asarray(direction, float)
        norm = float(np.hypot(*u))
        if norm == 0.0:
            return
        c = _rotate((np.asarray(contact, float) - np.asarray(vcom, float))[None], -yaw)
        d = _rotate((u / norm)[None], -yaw)
        r = np.empty((1, 3))
        r[0, :2] = _rotate((observed[:2] - predicted[:2])[None], -yaw)[0]
        r[0, 2] = observed[2] - predicted[2]
        keep = self.config.size - 1
        self._contacts = np.vstack([self._contacts[-keep:], c])
        self._directions = np.vstack([self._directions[-keep:], d])
        self._residuals = np.vstack([self._residuals[-keep:], r])
        self._weights = np.append(self._weights[-keep:], float(weight))

    def correct(self, predicted, contacts, directions, vcom, yaw: float) -> np.ndarray:
        """(N,3) predictions of the pushes (contacts (N,2), directions (N,2), table frame) corrected
        by the stored residuals near them; the input when the memory is empty."""
        predicted = np.asarray(predicted, float)
        if len(self) == 0 or len(predicted) == 0:
            return predicted
        cfg = self.config
        c = _rotate(np.asarray(contacts, float) - np.asarray(vcom, float), -yaw)
        u = np.asarray(directions, float)
        u = _rotate(u / np.maximum(np.linalg.norm(u, axis=1, keepdims=True), 1e-12), -yaw)
        dist2 = ((c[:, None, :] - self._contacts[None]) ** 2).sum(-1) / cfg.contact_scale ** 2
        cos = np.clip((u[:, None, :] * self._directions[None]).sum(-1), -1.0, 1.0)
        angle2 = np.arccos(cos) ** 2 / math.radians(cfg.angle_scale_deg) ** 2
        w = np.exp(-0.5 * (dist2 + angle2)) * self._weights[None]  # (N, M)
        mean = (w @ self._residuals) / (cfg.prior + w.sum(1, keepdims=True))
        out = predicted.copy()
        out[:, :2] += _rotate(mean[:, :2], yaw)
        out[:, 2] += mean[:, 2]
        return out
