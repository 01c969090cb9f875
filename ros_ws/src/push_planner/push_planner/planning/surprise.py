"""Did the object move more than the last push (or no push) can explain? (no ROS here)

A push of a straight segment moves the point of the object it touches about as far as the pusher
travels; a turn of the object by theta swings its VCOM about that point by up to 2 sin(theta/2)
times the object's radius more (a hook pushed far from its centre of mass). So between two frames
the VCOM can move by at most the push length plus that swing (0 with no push in between) plus a
tolerance for mask noise and settling. More means something else moved it: a reset of the world,
a hand, a driver restart. The object's area changing by more than a fraction means a different
object (or a different view). Either way the planner's goal mask and the PPE's history describe a
world that is gone, so the planner ends the episode FAILED with the reason rather than re-planning
from the new pose: a goal is relative to the object as it was when the goal arrived, and that
meaning is lost once someone else moves it.
"""
from __future__ import annotations

import math

import numpy as np

from push_perception.geometry import CameraModel, relative_pose

MOVE_TOLERANCE = 0.01        # m of VCOM motion beyond what the push explains
AREA_TOLERANCE = 0.3         # relative change of the mask area
SAME_OBJECT_OVERLAP = 0.75   # IoU at the best rotation below which two masks show different objects


def unexplained_motion(before, after, push_length: float = 0.0,
                       tolerance: float = MOVE_TOLERANCE, turn: float = 0.0) -> str:
    """Why `after` (a MaskState) cannot follow from `before` by a push of `push_length` m that
    turned the object by `turn` rad (measured between the two masks) ('' if it can)."""
    if not (before.valid and after.valid):
        return ''
    moved = float(np.linalg.norm(np.asarray(after.vcom) - np.asarray(before.vcom)))
    swing = 0.0
    if push_length > 0 and len(before.contour):
        radius = float(np.linalg.norm(np.asarray(before.contour) - np.asarray(before.vcom), axis=1).max())
        swing = 2.0 * abs(np.sin(turn / 2.0)) * radius
    allowed = push_length + swing + tolerance
    cause = 'without a push' if push_length == 0 else f'during a {push_length * 100:.1f} cm push'
    cause += f' that turned it {math.degrees(abs(turn)):.0f} deg' if swing else ''
    if moved > allowed:
        return (f'the object moved {moved * 100:.1f} cm {cause} (at most {allowed * 100:.1f} cm '
                'explained): moved by something else (a reset, a hand, a driver restart)')
    change = abs(after.area - before.area) / max(before.area, 1e-12)
    if change > AREA_TOLERANCE:
        return (f'the object area changed by {change * 100:.0f} % {cause}: a different object '
                'or view')
    return ''


def measured_turn(mask_before: np.ndarray, mask_after: np.ndarray, camera: CameraModel) -> float:
    """The object's turn (rad) from one mask to the other; 0 when they do not show one object."""
    try:
        rel = relative_pose(mask_before, mask_after, camera)
    except ValueError:
        return 0.0
    return float(rel.dyaw) if rel.overlap >= SAME_OBJECT_OVERLAP else 0.0
