"""The PCOM that best explains this episode's pushes under the FDE, with the PPE's estimate as prior.

The FDE predicts a push's change from the contact features and a PCOM. After a few pushes the
observed changes constrain where the PCOM can be: a point that makes the FDE predict what the masks
showed, push after push, is likelier than one that does not. This module places a grid of candidate PCOMs
inside the object's first contour, in the object's frame (origin the VCOM, a fixed point of a
rigid object's mask; axes turned by the tracked yaw), and scores them by

    log p(c) = -sum_i |FDE(push_i; c) - observed_i|_W^2 / 2 - |c - prior|^2 / (2 prior_scale^2),

with W scaling the translation by `translation_noise` and the turn by `rotation_noise_deg`. The
estimate is the posterior mean, its spread the posterior standard deviation times `spread_scale`
(calibrated: the planner plans with the mean only; the spread is what /push/markers shows). With
no push yet it is the prior. Each push's term is computed once, when it is added (one FDE batch
over the grid).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from push_perception.geometry import inside_polygon
from push_perception.transforms import rotate_vectors
from push_planner.planning.stage2 import predict_changes


@dataclass(frozen=True)
class FitConfig:
    spacing: float = 0.004              # m between candidate PCOMs
    translation_noise: float = 0.005    # m: how far the FDE's translation may be off per push ...
    rotation_noise_deg: float = 5.0     # ... and its turn
    prior_scale: float = 0.01           # m: the spread of the PPE's estimate around the truth
    size: int = 32                      # pushes kept (the oldest are dropped)
    spread_scale: float = 2.0           # the spread reported is the posterior's times this: the fit
                                        # counts every push as independent evidence, but the FDE errs
                                        # alike on the pushes of one object, so the posterior's own
                                        # spread is about half the error (bench_pcom_fit)


class PcomFit:
    """Posterior over the PCOM of one episode's object given its pushes so far."""

    def __init__(self, fde, contour: np.ndarray, vcom, config: FitConfig | None = None):
        """contour, vcom: the first mask's (table frame); the object's frame starts there at yaw 0."""
        self.fde, self.config = fde, config or FitConfig()
        local = np.asarray(contour, float) - np.asarray(vcom, float)
        lo, hi = local.min(0), local.max(0)
        s = self.config.spacing
        gx, gy = np.meshgrid(np.arange(lo[0] + s / 2, hi[0], s), np.arange(lo[1] + s / 2, hi[1], s))
        grid = np.column_stack([gx.ravel(), gy.ravel()])
        self.grid = grid[inside_polygon(grid, local)]
        self._loglik: list[np.ndarray] = []     # (G,) per push, oldest first

    def __len__(self) -> int:
        return len(self._loglik)

    def add(self, end, contact, normal, vcom, yaw: float, area: float, observed, weight: float = 1.0) -> None:
        """One push (table frame, made on the object at (vcom, tracked yaw)) and its observed
        change: its log-likelihood at every candidate, computed once, times `weight` (a short
        push scaled up to the full length by 1/s has weight s^2: planning/short_pushes.py)."""
        observed = np.asarray(observed, float)
        if not len(self.grid) or not np.all(np.isfinite(observed)):
            return
        cfg, vcom = self.config, np.asarray(vcom, float)
        pred = predict_changes(self.fde, end, contact, normal, vcom, rotate_vectors(self.grid, yaw) + vcom, area)
        err = pred - observed
        loglik = -((err[:, :2] ** 2).sum(1) / (2 * cfg.translation_noise ** 2)
                   + err[:, 2] ** 2 / (2 * math.radians(cfg.rotation_noise_deg) ** 2))
        self._loglik = (self._loglik + [weight * loglik])[-cfg.size:]

    def estimate(self, prior, vcom, yaw: float) -> tuple[np.ndarray, float]:
        """(PCOM in the table frame at the object's current (vcom, yaw), its spread in m: the
        posterior std times spread_scale) from the prior (table frame); the prior itself (and NaN)
        when there is no push or no grid."""
        prior = np.asarray(prior, float)
        if not self._loglik:
            return prior, math.nan
        vcom = np.asarray(vcom, float)
        prior_local = rotate_vectors((prior - vcom)[None], -yaw)[0]
        logp = sum(self._loglik) - ((self.grid - prior_local) ** 2).sum(1) / (2 * self.config.prior_scale ** 2)
        w = np.exp(logp - logp.max())
        w /= w.sum()
        mean = w @ self.grid
        std = self.config.spread_scale * float(math.sqrt(max(w @ ((self.grid - mean) ** 2).sum(1), 0.0)))
        return rotate_vectors(mean[None], yaw)[0] + vcom, std
