"""Sub-goals for stage 2 (as Push-Net makes them): a pose between the current and the goal pose.

The required change to the goal (dx, dy, dyaw) is cut to at most `max_translation` metres
(direction kept) and `max_rotation` radians, so that one push can plausibly achieve it; the
sub-goal mask is the current mask moved by that change (rotation about its VCOM).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from push_perception.geometry import CameraModel, transform_mask


@dataclass(frozen=True)
class SubGoal:
    """The change asked of the next push (m, m, rad; `table`) and the mask it should produce."""

    dx: float
    dy: float
    dyaw: float
    mask: np.ndarray

    @property
    def change(self) -> np.ndarray:
        return np.array([self.dx, self.dy, self.dyaw])


def bounded_change(dx: float, dy: float, dyaw: float, max_translation: float,
                   max_rotation: float) -> tuple[float, float, float]:
    """(dx, dy) scaled down to norm <= max_translation, dyaw clipped to +-max_rotation."""
    norm = float(np.hypot(dx, dy))
    scale = min(1.0, max_translation / norm) if norm > 0 else 1.0
    return dx * scale, dy * scale, float(np.clip(dyaw, -max_rotation, max_rotation))


def make_subgoal(mask: np.ndarray, camera: CameraModel, dx: float, dy: float, dyaw: float,
                 max_translation: float = 0.02, max_rotation: float = np.deg2rad(15.0)) -> SubGoal:
    """The sub-goal toward a goal that is (dx, dy, dyaw) away from the current mask."""
    sx, sy, syaw = bounded_change(dx, dy, dyaw, max_translation, max_rotation)
    return SubGoal(sx, sy, syaw, transform_mask(mask, camera, sx, sy, syaw))
