"""/push/markers: what the planner sees and does, as a visualization_msgs/MarkerArray in `table`.

One array per decision, every marker in namespace `push` with a fixed id (each replaces its
predecessor in RViz or Foxglove): the goal outline, the current contour, the sub-goal outline,
the chosen push as an arrow, the PCOM the planner planned with (its PCOM fit's, else the given
estimate), the next-best stage-2 pushes as faded lines, the fit's one-sigma disc about the PCOM,
and the outline where the forward model predicts the chosen push leaves the object (the next
array's contour is where it went). A marker with nothing to show is a DELETE.
"""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from push_perception.contract import TABLE_FRAME

GOAL, CONTOUR, SUBGOAL, PUSH, PCOM, CANDIDATES, PCOM_SPREAD, PREDICTED = range(8)
Z = 0.001                                        # m above the table, so the lines are not hidden


def _marker(marker_id: int, kind: int, stamp, rgba) -> Marker:
    m = Marker()
    m.header.frame_id, m.header.stamp = TABLE_FRAME, stamp
    m.ns, m.id, m.type, m.action = 'push', marker_id, kind, Marker.ADD
    m.pose.orientation.w = 1.0
    m.color = ColorRGBA(r=float(rgba[0]), g=float(rgba[1]), b=float(rgba[2]), a=float(rgba[3]))
    return m


def _outline(marker_id: int, stamp, contour, rgba) -> Marker:
    m = _marker(marker_id, Marker.LINE_STRIP, stamp, rgba)
    if contour is None or len(contour) < 3:
        m.action = Marker.DELETE
        return m
    m.scale.x = 0.002
    m.points = [Point(x=float(x), y=float(y), z=Z) for x, y in np.vstack([contour, contour[:1]])]
    return m


def moved_contour(contour: np.ndarray, vcom, change) -> np.ndarray | None:
    """`contour` turned by change[2] about `vcom`, then moved by (change[0], change[1])."""
    if change is None:
        return None
    c, s = np.cos(change[2]), np.sin(change[2])
    rel = np.asarray(contour, float) - vcom
    return rel @ np.array([[c, s], [-s, c]]) + np.asarray(vcom) + np.asarray(change[:2])


def decision_markers(stamp, goal_contour, contour, vcom, decision, pcom) -> MarkerArray:
    """The markers of one decision (contours in m, `table`; pcom (x, y) or None: the given
    estimate, shown unless the decision carries the PCOM it planned with)."""
    if decision.pcom is not None:
        pcom = decision.pcom
    goal = _outline(GOAL, stamp, goal_contour, (0.1, 0.8, 0.1, 0.9))
    current = _outline(CONTOUR, stamp, contour, (0.2, 0.4, 1.0, 0.9))
    subgoal = _outline(SUBGOAL, stamp, moved_contour(contour, vcom, decision.subgoal), (1.0, 0.7, 0.0, 0.7))
    push = _marker(PUSH, Marker.ARROW, stamp, (1.0, 0.1, 0.1, 1.0))
    if decision.start is None:
        push.action = Marker.DELETE
    else:
        push.scale.x, push.scale.y, push.scale.z = 0.004, 0.008, 0.01     # shaft, head width, head length
        push.points = [Point(x=float(decision.start[0]), y=float(decision.start[1]), z=Z),
                       Point(x=float(decision.end[0]), y=float(decision.end[1]), z=Z)]
    estimate = _marker(PCOM, Marker.SPHERE, stamp, (0.9, 0.1, 0.9, 1.0))
    if pcom is None or not np.all(np.isfinite(pcom)):
        estimate.action = Marker.DELETE
    else:
        estimate.pose.position.x, estimate.pose.position.y, estimate.pose.position.z = \
            float(pcom[0]), float(pcom[1]), Z
        estimate.scale.x = estimate.scale.y = estimate.scale.z = 0.01
    others = _marker(CANDIDATES, Marker.LINE_LIST, stamp, (1.0, 0.1, 0.1, 0.25))
    alternatives = getattr(decision, 'alternatives', None)
    if alternatives is None or len(alternatives) == 0:
        others.action = Marker.DELETE
    else:
        others.scale.x = 0.002
        others.points = [Point(x=float(x), y=float(y), z=Z) for row in alternatives
                         for x, y in (row[:2], row[2:])]
    spread = _marker(PCOM_SPREAD, Marker.CYLINDER, stamp, (0.9, 0.1, 0.9, 0.3))
    std = decision.pcom_std
    if estimate.action == Marker.DELETE or not np.isfinite(std):
        spread.action = Marker.DELETE
    else:
        spread.pose.position = estimate.pose.position
        spread.scale.x = spread.scale.y = 2.0 * float(std)
        spread.scale.z = 0.001
    predicted = _outline(PREDICTED, stamp, moved_contour(contour, vcom, decision.predicted), (0.0, 0.8, 0.9, 0.8))
    return MarkerArray(markers=[goal, current, subgoal, push, estimate, others, spread, predicted])
