"""Goal requests of the planner node (from /push/goal or the PushToPose action), ROS-free.

A goal is absolute in `table`: the VCOM at (x, y) and the object's tracked yaw (pose_tracker:
yaw 0 = its orientation when the driver first showed it). The planner itself plans toward a
relative turn, taken against the tracked yaw when the episode starts.
"""
from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field

from push_perception.transforms import wrap_angle
from push_planner.planning.causes import CAUSE_NONE
from push_planner.planning.goal import Goal
from push_planner.planning.tolerances import with_tolerances
from push_planner.planning.two_stage import STAGE_ORIENT, STAGE_TRANSLATE, PlannerConfig

SAME_POSITION = 0.001               # m: a goal this close to another one is the same goal ...
SAME_YAW = math.radians(0.5)        # ... if its yaw is this close too

# Outcomes of a request (PlannerStatus.OUTCOME_* and the action's; CANCELED only the action's).
SUCCEEDED, FAILED, REJECTED, PREEMPTED, CANCELED = 'SUCCEEDED', 'FAILED', 'REJECTED', 'PREEMPTED', 'CANCELED'


@dataclass
class GoalRequest:
    goal: Goal                          # absolute: VCOM position (m) and tracked yaw (rad)
    source: str = 'topic'               # 'topic' (/push/goal) or 'action'
    position_tolerance: float = 0.0     # m; 0 = the planner's default
    yaw_tolerance: float = 0.0          # rad; 0 = the planner's default
    received: float = 0.0               # time.monotonic() at arrival
    goal_id: int = 0
    cancel_requested: bool = False
    outcome: str = ''                   # '' while pending or running
    cause: int = CAUSE_NONE             # causes.CAUSE_*: why it ended
    reason: str = ''
    errors: tuple = (math.nan, math.nan)
    pushes: dict = field(default_factory=lambda: {STAGE_TRANSLATE: 0, STAGE_ORIENT: 0})
    done: threading.Event = field(default_factory=threading.Event)

    def finish(self, outcome: str, cause: int, reason: str, errors: tuple | None = None) -> None:
        self.outcome, self.cause, self.reason = outcome, cause, reason
        if errors is not None:
            self.errors = (float(errors[0]), float(errors[1]))
        self.done.set()


def same_goal(a: Goal, b: Goal) -> bool:
    """Within 1 mm and 0.5 deg of each other (the yaw compared as a direction)."""
    return (math.hypot(a.x - b.x, a.y - b.y) <= SAME_POSITION
            and abs(wrap_angle(a.yaw - b.yaw)) <= SAME_YAW)


def is_repeat(request: GoalRequest, pursued: GoalRequest | None, last: GoalRequest | None) -> bool:
    """A /push/goal that changes nothing: the goal pursued (or held) now, or the last one if it
    succeeded. Action goals are never repeats: each one is a new goal handle."""
    if request.source != 'topic':
        return False
    if pursued is not None:
        return same_goal(request.goal, pursued.goal)
    return last is not None and last.outcome == SUCCEEDED and same_goal(request.goal, last.goal)


def relative_goal(goal: Goal, tracked_yaw: float) -> Goal:
    """The planner's goal: the same position, and the turn from the tracked yaw now (the short way)."""
    return Goal(goal.x, goal.y, wrap_angle(goal.yaw - tracked_yaw))


def episode_config(config: PlannerConfig, request: GoalRequest) -> PlannerConfig:
    """The planner config at the request's goal region (a tolerance not above 0 keeps the config's),
    with the stop margins, look-ahead target, stage-2 step limit and short pushes that go with it
    (planning.tolerances, as `evaluate --position-tolerance` plans); ValueError if it cannot be."""
    if not (request.position_tolerance > 0 or request.yaw_tolerance > 0):
        return config
    return with_tolerances(config,
                           request.position_tolerance if request.position_tolerance > 0 else config.position_tolerance,
                           math.degrees(request.yaw_tolerance) if request.yaw_tolerance > 0
                           else config.orientation_tolerance_deg)


def waiting_for(has_camera: bool, frame_state, has_ppe: bool) -> list[str]:
    """What the graph still lacks before an episode can start ([] = ready)."""
    missing = []
    if not has_camera:
        missing.append('a camera model (camera_info and camera_pose)')
    if frame_state is None:
        missing.append('a mask with its object state')
    elif not frame_state.valid:
        missing.append(f'a mask that shows the object ({frame_state.reason})')
    if not has_ppe:
        missing.append('the PPE (/push/pcom)')
    return missing
