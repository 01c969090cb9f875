"""Planar pose conversions: yaw <-> quaternion (rotations about the table's z axis) and angle wrapping."""
from __future__ import annotations

import math

import numpy as np


def yaw_from_quaternion(x: float, y: float, z: float, w: float) -> float:
    """The rotation about z (rad) of a quaternion of any norm; NaN for a zero or non-finite one."""
    n = x * x + y * y + z * z + w * w
    if not math.isfinite(n) or n < 1e-12:
        return float('nan')
    return math.atan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z)


def quaternion_from_yaw(yaw: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation by yaw (rad) about z."""
    return 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)


def wrap_angle(angle):
    """Angle(s) wrapped into [-pi, pi) (float or array)."""
    if np.ndim(angle) == 0:
        return (float(angle) + math.pi) % (2.0 * math.pi) - math.pi
    return (np.asarray(angle, float) + np.pi) % (2.0 * np.pi) - np.pi


def rotate_vectors(v: np.ndarray, yaw) -> np.ndarray:
    """(N,2) vectors v turned by yaw (a scalar or (N,), rad)."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.column_stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1]])
