"""Planner node: pushes the object to each /push/goal with the hybrid 2-stage planner.

A goal is checked at once (frame `table`, finite, inside the object workspace, a camera model and
a valid mask received): a bad one gets a REJECTED status with the reason and leaves a running
episode alone. A good one preempts the running episode (PREEMPTED status for the old goal id) once
the push in flight, if any, has ended; the new episode starts from the frame after it.
A worker thread runs the episode with `planning.episode_loop.run_episode` (the evaluator's loop),
so callbacks keep flowing while it waits: per decision it publishes a /push/status; the
`DdsDriver` sends the /push/command and waits for its /push/result and the frame after it (mask +
object state stamped PushResult.mask_stamp, or the first after the result); `RemotePpe` waits for
the PPE's /push/pcom stamped like that mask (falling back to the VCOM, logged). A rejected or
failed push, a timeout, a lost mask, masks that stop coming, or an object that moved more than
the pushes explain (`planning.surprise`) ends the episode FAILED with that reason.

Every PushCommand carries an id unique across processes (`push_perception.command_id`) and the
goal id; a PushResult for an id this planner did not issue is ignored (debug log).
"""
from __future__ import annotations

import dataclasses
import math
import threading
import time

import numpy as np
from geometry_msgs.msg import PointStamped, PoseStamped
from push_msgs.msg import PlannerStatus, PushCommand, PushResult
from rclpy.node import Node

from push_planner.models.cap import load_cap
from push_planner.models.fde import load_fde
from push_perception.command_id import CommandIds
from push_perception.contract import TABLE_FRAME
from push_perception.qos import RELIABLE
from push_perception.transforms import yaw_from_quaternion
from push_planner.planning.goal import Goal, validate_goal
from push_planner.nodes.dds_driver import DdsDriver, Preempted, RemotePpe
from push_planner.nodes.observations import Observations
from push_planner.models.weights import default_model_path
from push_planner.nodes.ros_common import param, run_node, stamp_ns
from push_planner.planning.episode_loop import EpisodeListener, run_episode
from push_planner.planning.presets import DEFAULT_PLANNER, PRESETS, preset_config
from push_planner.planning.surprise import MOVE_TOLERANCE
from push_planner.planning.two_stage import OUTCOME_REJECTED, PlannerConfig, TwoStagePlanner

CONFIG_DOCS = {
    'candidates': 'stage-2 candidate pushes sampled per decision',
    'candidate_source': "where stage-2 candidates come from: 'cap' or 'uniform' (baseline)",
    'subgoal_max_translation': 'largest translation of one sub-goal (m)',
    'subgoal_max_rotation_deg': 'largest rotation of one sub-goal (deg)',
    'deg_per_cm': 'stage-2 cost: this many degrees of yaw error weigh as much as 1 cm',
    'stage1_tolerance': 'stage 1 hands over to stage 2 once the position error is below this (m)',
    'stage1_max_steps': 'stage 1 hands over to stage 2 after this many pushes',
    'stage2_max_steps': 'the episode fails after this many stage-2 pushes',
    'position_tolerance': 'goal region: position error (m)',
    'orientation_tolerance_deg': 'goal region: orientation error (deg)',
    'stop_margin': 'the planner declares success this far inside the position tolerance (m)',
    'stop_margin_deg': 'the planner declares success this far inside the orientation tolerance (deg)',
    'push_forward': "pushes end this far beyond the first contact (m; the paper's 0.025)",
    'stage1_long_forward': 'stage-1 forward distance when far from the goal (m)',
    'stage1_long_distance': 'stage 1 is "far" above this position error (m)',
    'stage1_approach': 'stage-1 pushes start this far before the first contact (m)',
    'stage1_lateral_offset': 'stage 1 also tries lines this far (and twice) beside the PCOM and takes '
                             'the one the FDE says turns best toward the goal yaw (m); 0 = off',
    'track_yaw': 'orientation error from the yaw tracked mask to mask, modulo the detected symmetry',
    'stage2_search': "stage 2: 'subgoal' (the paper's one-step search) or 'lookahead' (beam search)",
    'lookahead_depth': 'look-ahead: pushes per searched sequence',
    'lookahead_beam': 'look-ahead: predicted states expanded per depth',
    'lookahead_branch': 'look-ahead: uniform pushes tried from each expanded state',
    'lookahead_target_position': 'look-ahead: position error it aims for (m, inside the goal region)',
    'lookahead_target_orientation_deg': 'look-ahead: orientation error it aims for (deg)',
    'seed': 'seed of the candidate sampling (reset for every goal)',
}


class Planner(Node):
    def __init__(self):
        super().__init__('planner')
        planner = str(param(self, 'planner', DEFAULT_PLANNER,
                            f"planner preset: {' or '.join(PRESETS)} (the paper's method); the "
                            'parameters below override single fields of it'))
        defaults = preset_config(planner)
        values = {f.name: param(self, f.name, getattr(defaults, f.name), CONFIG_DOCS[f.name])
                  for f in dataclasses.fields(PlannerConfig)}
        self._config = PlannerConfig(**values)
        self._config.check()
        cap_path = param(self, 'cap_path', default_model_path('cap.pt'), 'CAP weights (.pt + .json)')
        fde_path = param(self, 'fde_path', default_model_path('fde.pt'), 'FDE weights (.pt + .json)')
        self._result_timeout = float(param(self, 'result_timeout', 30.0,
                                           'an episode fails if a PushResult takes longer (s)'))
        self._frame_timeout = float(param(self, 'frame_timeout', 5.0,
                                          'an episode fails if the mask after a push takes longer (s)'))
        self._pcom_timeout = float(param(self, 'pcom_timeout', 1.0,
                                         'wait this long for the PPE after a push, then use the VCOM (s)'))
        self._ppe_start_timeout = float(param(self, 'ppe_start_timeout', 5.0,
                                              "wait this long for the PPE's first estimate of a new "
                                              'episode before the first push (s); 0 = do not wait'))
        self._mask_timeout = float(param(self, 'mask_timeout', 5.0,
                                         'an episode fails if no mask came for this long before a push (s)'))
        self._move_tolerance = float(param(self, 'move_tolerance', MOVE_TOLERANCE,
                                           'an episode fails if the object moved this much more than '
                                           'the last push explains (m)'))
        self._speed = float(param(self, 'push_speed', 0.0, "pusher speed (m/s); 0 = the driver's default"))
        plane_height = float(param(self, 'plane_height', 0.02,
                                   'table-plane height (m) of the camera model (as perception)'))
        self._cap, self._fde = load_cap(cap_path), load_fde(fde_path)
        self.get_logger().info(f'CAP from {cap_path}, FDE from {fde_path}')
        self._cond = threading.Condition()
        self._obs = Observations(self, plane_height, int(param(self, 'frame_buffer', 16,
                                 'masks and object states kept for matching')), lock=self._cond)
        self.frames = self._obs.frames
        self.results: dict[int, tuple[PushResult, int]] = {}   # by id: (result, frames.count then)
        self.pcoms: dict[int, np.ndarray] = {}                  # by mask stamp
        self.pcom_count = 0            # PCOM estimates received so far
        self.goal_pcom_count = 0       # ... when the current goal was accepted
        self.pcom_floor = 0            # stamp of the frame after the push in flight at that goal
        self._goal_count = 0
        self._next: tuple[int, Goal] | None = None
        self._shutdown = False
        self._ids = CommandIds()
        self._goal_id = 0              # the goal of the running episode
        self._status_pub = self.create_publisher(PlannerStatus, '/push/status', RELIABLE)
        self._command_pub = self.create_publisher(PushCommand, '/push/command', RELIABLE)
        self.create_subscription(PoseStamped, '/push/goal', self._on_goal, RELIABLE)
        self.create_subscription(PushResult, '/push/result', self._on_result, RELIABLE)
        self.create_subscription(PointStamped, '/push/pcom', self._on_pcom, RELIABLE)
        self._worker = threading.Thread(target=self._work, name='planner_episodes', daemon=True)
        self._worker.start()

    # ---- callbacks (executor thread) --------------------------------------------------------
    def _on_result(self, msg: PushResult) -> None:
        if not self._ids.issued(msg.id):
            self.get_logger().debug(f'PushResult {msg.id} (goal {msg.goal_id}) ignored: not a '
                                    'command of this planner')
            return
        with self._cond:
            self.results[msg.id] = (msg, self.frames.count)
            while len(self.results) > 32:
                self.results.pop(next(iter(self.results)))
            self._cond.notify_all()

    def _on_pcom(self, msg: PointStamped) -> None:
        if msg.header.frame_id != TABLE_FRAME or not (math.isfinite(msg.point.x) and math.isfinite(msg.point.y)):
            self.get_logger().warning(f"PCOM ignored: frame '{msg.header.frame_id}', "
                                      f'({msg.point.x}, {msg.point.y})')
            return
        with self._cond:
            self.pcoms[stamp_ns(msg.header.stamp)] = np.array([msg.point.x, msg.point.y])
            self.pcom_count += 1
            while len(self.pcoms) > 32:
                self.pcoms.pop(next(iter(self.pcoms)))
            self._cond.notify_all()

    def _on_goal(self, msg: PoseStamped) -> None:
        q, p = msg.pose.orientation, msg.pose.position
        goal = Goal(p.x, p.y, yaw_from_quaternion(q.x, q.y, q.z, q.w))
        with self._cond:
            self._goal_count += 1
            goal_id = self._goal_count
            reason = validate_goal(goal.x, goal.y, goal.yaw, msg.header.frame_id)
            frame = self.frames.latest()
            if not reason and self._obs.camera is None:
                reason = 'no camera model yet (camera_info and camera_pose)'
            elif not reason and frame is None:
                reason = 'no mask with its object state received yet'
            elif not reason and not frame.state.valid:
                reason = f'the latest mask shows no object: {frame.state.reason}'
            if reason:
                self.get_logger().warning(f'goal {goal_id} rejected: {reason}')
                self._status(goal_id, goal, PlannerStatus.STAGE_DONE, PlannerStatus.OUTCOME_REJECTED,
                             reason)
                return
            if self._next is not None:
                old_id, old_goal = self._next
                self._status(old_id, old_goal, PlannerStatus.STAGE_DONE,
                             PlannerStatus.OUTCOME_PREEMPTED, f'preempted by goal {goal_id}')
            self.get_logger().info(f'goal {goal_id}: ({goal.x:.3f}, {goal.y:.3f}) m, '
                                   f'{math.degrees(goal.yaw):.1f} deg')
            self._next = (goal_id, goal)
            self.goal_pcom_count, self.pcom_floor = self.pcom_count, 0
            self._cond.notify_all()

    # ---- episodes (worker thread) -----------------------------------------------------------
    def _work(self) -> None:
        while True:
            with self._cond:
                while self._next is None and not self._shutdown:
                    self._cond.wait(0.5)
                if self._shutdown:
                    return
                goal_id, goal = self._next
                self._next = None
            try:
                self._run(goal_id, goal)
            except Preempted:
                with self._cond:
                    if self._shutdown:
                        return
                    new_id = self._next[0]
                self.get_logger().info(f'goal {goal_id} preempted by goal {new_id}')
                self._status(goal_id, goal, PlannerStatus.STAGE_DONE, PlannerStatus.OUTCOME_PREEMPTED,
                             f'preempted by goal {new_id}')

    def wait(self, get, timeout: float, preemptible: bool = True):
        """get() under the lock until it is not None or timeout s pass (None); Preempted on a new
        goal (when preemptible) or on shutdown."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                if (preemptible and self._next is not None) or self._shutdown:
                    raise Preempted()
                value = get()
                if value is not None or time.monotonic() >= deadline:
                    return value
                self._cond.wait(min(0.05, max(deadline - time.monotonic(), 0.0)))

    def last_mask_time(self) -> float:
        return self._obs.last_mask_time

    def push_settled(self, frame) -> None:
        """The frame after a push is in: a goal that came during the push starts from it."""
        with self._cond:
            if self._next is not None:
                self.pcom_floor = frame.stamp

    def _run(self, goal_id: int, goal: Goal) -> None:
        with self._cond:
            frame, camera = self.frames.latest(), self._obs.camera
            self._goal_id = goal_id
        planner = TwoStagePlanner(self._cap, self._fde, camera, dataclasses.replace(self._config))
        driver = DdsDriver(self, frame, self._result_timeout, self._frame_timeout, self._mask_timeout,
                           self._move_tolerance)
        ppe = RemotePpe(self, self._ppe_start_timeout, self._pcom_timeout)
        result = run_episode(driver, planner, ppe, goal, frame, _StatusListener(self, goal_id, goal))
        with self._cond:
            if self._next is not None and result.decisions and not result.decisions[-1].done:
                raise Preempted()                # the push in flight ended badly after a newer goal
        if result.outcome == OUTCOME_REJECTED:
            self._status(goal_id, goal, PlannerStatus.STAGE_DONE, PlannerStatus.OUTCOME_REJECTED,
                         result.reason)
        elif not result.decisions[-1].done:       # ended by the driver, a lost mask or the step cap
            d = result.decisions[-1]
            self.get_logger().warning(f'goal {goal_id} failed: {result.reason}')
            uncounted = planner.total_steps - result.pushes
            self._status(goal_id, goal, PlannerStatus.STAGE_DONE, PlannerStatus.OUTCOME_FAILED,
                         result.reason, d.step - uncounted, result.pushes, decision_errors(d))
        else:
            self.get_logger().info(f'goal {goal_id} ended after {result.pushes} pushes: {result.reason}')

    # ---- outputs ----------------------------------------------------------------------------
    def publish_command(self, start, end) -> int:
        """Sends one push for the running goal; returns its command id."""
        msg = PushCommand()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = TABLE_FRAME
        msg.id, msg.goal_id = self._ids.next(), self._goal_id
        msg.start.x, msg.start.y = float(start[0]), float(start[1])
        msg.end.x, msg.end.y = float(end[0]), float(end[1])
        msg.speed = self._speed
        self._command_pub.publish(msg)
        return msg.id

    def _status(self, goal_id: int, goal: Goal, stage: int, outcome: int, reason: str,
                step: int = 0, total: int = 0, errors: tuple | None = None) -> None:
        msg = PlannerStatus()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = TABLE_FRAME
        msg.goal_id, msg.stage, msg.outcome, msg.reason = goal_id, stage, outcome, reason
        msg.step, msg.total_steps = int(step), int(total)
        if errors is not None:
            msg.position_error, msg.orientation_error = float(errors[0]), float(errors[1])
            msg.orientation_ambiguous = bool(errors[2])
        else:
            msg.position_error = msg.orientation_error = float('nan')
        msg.goal.x, msg.goal.y, msg.goal.theta = float(goal.x), float(goal.y), float(goal.yaw)
        self._status_pub.publish(msg)

    def destroy_node(self):
        with self._cond:
            self._shutdown = True
            self._cond.notify_all()
        self._worker.join(timeout=5.0)
        return super().destroy_node()


class _StatusListener(EpisodeListener):
    """Publishes a /push/status for the start and for every decision of an episode."""

    def __init__(self, node: Planner, goal_id: int, goal: Goal):
        self.node, self.goal_id, self.goal = node, goal_id, goal

    def on_start(self, planner, frame) -> None:
        self.planner = planner
        if self.node._ppe_start_timeout > 0:
            err = planner.errors(frame.mask, frame.state)
            self.node._status(self.goal_id, self.goal, PlannerStatus.STAGE_TRANSLATE,
                              PlannerStatus.OUTCOME_NONE, "waiting for the PPE's first estimate",
                              errors=(err.position, err.orientation, err.ambiguous))

    def on_decision(self, d, frame, pcom) -> None:
        executed = self.planner.total_steps - (0 if d.done else 1)     # d's own push not yet
        self.node._status(self.goal_id, self.goal, d.stage, d.outcome, d.reason,
                          d.step if d.done else d.step - 1, executed, decision_errors(d))


def decision_errors(d) -> tuple[float, float, bool]:
    """(position m, |orientation| rad, ambiguous) of a decision, for a status."""
    return d.position_error, d.orientation_error, d.ambiguous


def main(args=None):
    run_node(Planner, 'planner', args)


if __name__ == '__main__':
    main()
