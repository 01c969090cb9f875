"""Did the object move more than the last push (or no push) can explain? (no ROS here)

A push of a straight segment moves the object at most as far as the pusher travels, so between
two frames the VCOM can move by at most the push length (0 with no push in between) plus a
tolerance for mask noise and settling. More means something else moved it: a reset of the world,
a hand, a driver restart. The object's area changing by more than a fraction means a different
object (or a different view). Either way the planner's goal mask and the PPE's history describe a
world that is gone, so the planner ends the episode FAILED with the reason rather than re-planning
from the new pose: a goal is relative to the object as it was when the goal arrived, and that
meaning is lost once someone else moves it.
"""
from __future__ import annotations

import numpy as np

MOVE_TOLERANCE = 0.01        # m of VCOM motion beyond what the push explains
AREA_TOLERANCE = 0.3         # relative change of the mask area


def unexplained_motion(before, after, push_length: float = 0.0,
                       tolerance: float = MOVE_TOLERANCE) -> str:
    """Why `after` (a MaskState) cannot follow from `before` by a push of `push_length` m ('' if it can)."""
    if not (before.valid and after.valid):
        return ''
    moved = float(np.linalg.norm(np.asarray(after.vcom) - np.asarray(before.vcom)))
    allowed = push_length + tolerance
    cause = 'without a push' if push_length == 0 else f'during a {push_length * 100:.1f} cm push'
    if moved > allowed:
        return (f'the object moved {moved * 100:.1f} cm {cause} (at most {allowed * 100:.1f} cm '
                'explained): moved by something else (a reset, a hand, a driver restart)')
    change = abs(after.area - before.area) / max(before.area, 1e-12)
    if change > AREA_TOLERANCE:
        return (f'the object area changed by {change * 100:.0f} % {cause}: a different object '
                'or view')
    return ''
