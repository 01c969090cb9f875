"""Goals (docs/ARCHITECTURE.md, "Object pose and goals"): validation, the goal mask, the errors.

A goal (x, y, yaw) asks for the VCOM at (x, y) and the object turned by yaw relative to its
orientation when the goal arrived. The goal mask is the mask at goal time rotated by yaw about its
VCOM and moved to (x, y); the orientation error is always measured between masks.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from push_perception.contract import OBJECT_WORKSPACE, TABLE_FRAME
from push_perception.geometry import CameraModel, MaskState, relative_pose, transform_mask



@dataclass(frozen=True)
class Goal:
    """A goal pose: VCOM position (m, `table`) and the rotation asked for (rad)."""

    x: float
    y: float
    yaw: float

    @property
    def position(self) -> np.ndarray:
        return np.array([self.x, self.y])


def validate_goal(x: float, y: float, yaw: float, frame: str = TABLE_FRAME,
                  workspace: float = OBJECT_WORKSPACE) -> str:
    """Why the goal cannot be pursued, '' if it can."""
    if frame != TABLE_FRAME:
        return f"goal frame '{frame}' is not '{TABLE_FRAME}'"
    if not all(math.isfinite(v) for v in (x, y, yaw)):
        return f'goal has NaN or infinite values (x={x}, y={y}, yaw={yaw})'
    if abs(x) > workspace or abs(y) > workspace:
        return f'goal ({x:.3f}, {y:.3f}) outside the object workspace |x|, |y| <= {workspace} m'
    return ''


def truth_errors(start, final, goal: Goal) -> tuple[float, float]:
    """(position m, |yaw| rad) of the true pose `final` (centroid x, y, yaw) from the goal, for an
    object that was at `start` when the goal arrived (its yaw is relative to that)."""
    yaw = math.remainder(final[2] - start[2] - goal.yaw, 2 * math.pi)
    return math.hypot(final[0] - goal.x, final[1] - goal.y), abs(yaw)


def goal_mask(mask: np.ndarray, state: MaskState, camera: CameraModel, goal: Goal) -> np.ndarray:
    """The mask at goal time rotated by goal.yaw about its VCOM, then its VCOM moved to (x, y)."""
    return transform_mask(mask, camera, goal.x - state.vcom[0], goal.y - state.vcom[1], goal.yaw)


@dataclass(frozen=True)
class GoalErrors:
    """How far the current mask is from the goal."""

    dx: float                 # goal position - VCOM (m, `table`)
    dy: float
    dyaw: float               # rotation that turns the current mask into the goal mask (rad)
    ambiguous: bool           # another rotation fits nearly as well (near-symmetric shape)

    @property
    def position(self) -> float:
        """|VCOM - goal position| (m)."""
        return math.hypot(self.dx, self.dy)

    @property
    def orientation(self) -> float:
        """|orientation error| (rad)."""
        return abs(self.dyaw)


def goal_errors(mask: np.ndarray, state: MaskState, goal_mask_: np.ndarray, goal: Goal,
                camera: CameraModel) -> GoalErrors:
    """Position error from the VCOM, orientation error from relative_pose(mask, goal mask).

    For a (near) symmetric shape the masks match at several rotations: the smaller turn is taken,
    since either one reaches the goal mask.
    """
    rel = relative_pose(mask, goal_mask_, camera)
    d = goal.position - state.vcom
    dyaw = rel.dyaw
    if rel.ambiguous and abs(rel.second_dyaw) < abs(dyaw):
        dyaw = rel.second_dyaw
    return GoalErrors(float(d[0]), float(d[1]), float(dyaw), bool(rel.ambiguous))


def in_goal_region(errors: GoalErrors, position_tolerance: float,
                   orientation_tolerance: float) -> bool:
    """Both errors inside the goal region (m, rad)."""
    return errors.position <= position_tolerance and errors.orientation <= orientation_tolerance
