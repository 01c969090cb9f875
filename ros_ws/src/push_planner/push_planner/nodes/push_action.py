"""The PushToPose action on /push/push_to_pose: each goal handle becomes a GoalRequest of the
planner node, the same machinery /push/goal forwards into (nav2's NavigateToPose pattern).

Every goal is accepted; one the planner refuses ends at once with outcome REJECTED and the
reason. Feedback follows every push; a cancel is honoured after the push in flight.
"""
from __future__ import annotations

import time

from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup

from push_msgs.action import PushToPose
from push_perception.transforms import yaw_from_quaternion
from push_planner.planning.causes import CAUSE_OTHER
from push_planner.planning.goal import Goal
from push_planner.planning.goal_requests import (CANCELED, FAILED, PREEMPTED, REJECTED, SUCCEEDED,
                                                 GoalRequest)
from push_planner.planning.two_stage import STAGE_ORIENT, STAGE_TRANSLATE

ACTION_NAME = '/push/push_to_pose'
RESULT_OUTCOMES = {SUCCEEDED: PushToPose.Result.OUTCOME_SUCCEEDED, FAILED: PushToPose.Result.OUTCOME_FAILED,
                   REJECTED: PushToPose.Result.OUTCOME_REJECTED, CANCELED: PushToPose.Result.OUTCOME_CANCELED,
                   PREEMPTED: PushToPose.Result.OUTCOME_PREEMPTED}


def request_from_goal(goal: PushToPose.Goal) -> tuple[GoalRequest, str]:
    """The request of an action goal, and its frame (checked by the planner with the rest)."""
    p, q = goal.target.pose.position, goal.target.pose.orientation
    request = GoalRequest(Goal(p.x, p.y, yaw_from_quaternion(q.x, q.y, q.z, q.w)), 'action',
                          goal.position_tolerance, goal.yaw_tolerance, time.monotonic())
    return request, goal.target.header.frame_id


def result_of(request: GoalRequest) -> PushToPose.Result:
    result = PushToPose.Result()
    result.outcome, result.cause, result.reason = RESULT_OUTCOMES[request.outcome], request.cause, request.reason
    result.position_error, result.orientation_error = request.errors
    result.translate_pushes = int(request.pushes[STAGE_TRANSLATE])
    result.orient_pushes = int(request.pushes[STAGE_ORIENT])
    return result


class PushToPoseServer:
    """Serves the action for `planner`, whose `submit(request, frame, feedback)` queues a request
    (or ends it as REJECTED) and `request_cancel(request)` asks it to stop."""

    def __init__(self, planner):
        self._planner = planner
        self._server = ActionServer(planner, PushToPose, ACTION_NAME, self._execute,
                                    goal_callback=lambda _goal: GoalResponse.ACCEPT,
                                    cancel_callback=self._on_cancel,
                                    callback_group=ReentrantCallbackGroup())
        self._requests = {}          # goal uuid bytes -> GoalRequest

    def _on_cancel(self, goal_handle) -> CancelResponse:
        request = self._requests.get(bytes(goal_handle.goal_id.uuid))
        if request is None or request.done.is_set():
            return CancelResponse.REJECT
        self._planner.request_cancel(request)
        return CancelResponse.ACCEPT

    def _execute(self, goal_handle) -> PushToPose.Result:
        request, frame = request_from_goal(goal_handle.request)
        key = bytes(goal_handle.goal_id.uuid)
        self._requests[key] = request
        try:
            self._planner.submit(request, frame, goal_handle.publish_feedback)
            while not request.done.wait(0.2):
                if self._planner.shutting_down:
                    request.finish(FAILED, CAUSE_OTHER, 'the planner is shutting down')
        finally:
            self._requests.pop(key, None)
        if request.outcome == SUCCEEDED:
            goal_handle.succeed()
        elif request.outcome == CANCELED and goal_handle.is_cancel_requested:
            goal_handle.canceled()
        else:
            goal_handle.abort()
        return result_of(request)

    def destroy(self) -> None:
        self._server.destroy()
