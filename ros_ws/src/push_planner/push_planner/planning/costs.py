"""The stage-2 cost: how far a (predicted) change of pose is from the required one.

    cost = (dx - rx)^2 + (dy - ry)^2 + (wrap(dyaw - ryaw) * 0.01 m / radians(deg_per_cm))^2  (m^2)

i.e. `deg_per_cm` degrees of yaw weigh as much as 1 cm of translation. The planner ranks its
candidates by it, and the model card's CAP-vs-uniform figure ranks by the same function.
"""
from __future__ import annotations

import numpy as np

from push_perception.transforms import wrap_angle

DEG_PER_CM = 10.0            # default weight: 10 deg of yaw error cost as much as 1 cm


def change_cost(predicted: np.ndarray, required, deg_per_cm: float = DEG_PER_CM) -> np.ndarray:
    """(N,) weighted squared error (m^2) of (N,3) predicted changes against the required (3,) or (N,3)."""
    diff = np.asarray(predicted, float) - np.asarray(required, float)
    yaw = wrap_angle(diff[:, 2])
    metres_per_rad = 0.01 / np.deg2rad(deg_per_cm)
    return diff[:, 0] ** 2 + diff[:, 1] ** 2 + (yaw * metres_per_rad) ** 2
