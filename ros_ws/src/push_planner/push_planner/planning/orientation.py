"""The object's orientation through an episode: its rotational symmetry and its tracked yaw.

`symmetry_order` reads the symmetry of the shape off the first mask: the mask rotated about its
VCOM by 360/k deg overlaps itself (IoU >= threshold) for every multiple of 360/k: order k (1 = no
symmetry), or at every angle: continuous (0). `YawTracker` registers each mask against the
episode's first mask within a window around the previous yaw (one push turns an object by a
bounded amount), so a near-symmetric match far from it is never taken, and the estimate does not
drift as a chain of push-to-push registrations would. Errors to a goal yaw are taken modulo the
symmetry; a continuous shape has none.
"""
from __future__ import annotations

import math

import numpy as np

from push_perception.geometry import CameraModel, register_near, rotation_ious
from push_perception.transforms import wrap_angle

CONTINUOUS = 0
SYMMETRY_IOU = 0.93            # tuned on the training and validation shapes (docs/ARCHITECTURE.md)
MAX_ORDER = 8
TRACK_WINDOW_DEG = 40.0        # one push turns the object by less than this


def symmetry_order(mask: np.ndarray, camera: CameraModel, threshold: float = SYMMETRY_IOU,
                   max_order: int = MAX_ORDER) -> int:
    """CONTINUOUS (0) or the largest order k <= max_order of the shape's rotational symmetry (1: none)."""
    angles = np.deg2rad(np.arange(2.0, 360.0, 2.0))
    ious = rotation_ious(mask, mask, camera, angles)
    if ious.min() >= threshold:
        return CONTINUOUS
    for k in range(max_order, 1, -1):
        turns = np.deg2rad(360.0 * np.arange(1, k) / k)
        if rotation_ious(mask, mask, camera, turns).min() >= threshold:
            return k
    return 1


def symmetric_error(error: float, order: int) -> float:
    """A yaw error (rad) reduced modulo the symmetry: the smallest equivalent turn (0 if continuous)."""
    if order == CONTINUOUS:
        return 0.0
    period = 2.0 * math.pi / order
    return float((error + period / 2.0) % period - period / 2.0)


class YawTracker:
    """The yaw of the object relative to the first mask of the episode (rad, unwrapped)."""

    def __init__(self, camera: CameraModel, first_mask: np.ndarray, order: int,
                 window_deg: float = TRACK_WINDOW_DEG):
        self.camera, self.reference, self.order = camera, first_mask, order
        self.window_deg = window_deg
        self.yaw = 0.0
        self.overlap = 1.0

    def update(self, mask: np.ndarray) -> float:
        """Registers `mask` near the previous yaw; returns the new yaw."""
        if self.order == CONTINUOUS:
            return self.yaw
        found, self.overlap = register_near(self.reference, mask, self.camera, wrap_angle(self.yaw),
                                            self.window_deg)
        self.yaw += float(wrap_angle(found - self.yaw))
        return self.yaw

    def error_to(self, goal_yaw: float) -> float:
        """Signed turn (rad) still needed to reach goal_yaw (relative to the first mask), modulo symmetry."""
        return symmetric_error(float(wrap_angle(goal_yaw - self.yaw)), self.order)
