"""Planner node: pushes the object to each goal with the hybrid 2-stage planner.

Goals come from /push/goal (geometry_msgs/PoseStamped) and from the PushToPose action on
/push/push_to_pose (push_action.py); both become a GoalRequest. A goal is absolute in `table`:
the VCOM position and the tracked yaw that /push/object_pose publishes for every mask
(planning.pose_tracker). A bad goal (frame, NaN, workspace) gets a REJECTED status at once and
leaves a running episode alone; a /push/goal repeating the goal pursued (or the last one
reached) changes nothing; any other goal preempts the running or held one (PREEMPTED). A goal
that arrives before the graph is ready (camera model, object state, PPE) is held, the newest
one, for `goal_hold_timeout` s, with a /push/status saying what it waits for.

A worker thread runs each episode with `planning.episode_loop.run_episode` (the evaluator's
loop), so callbacks keep flowing while it waits: per decision it publishes a /push/status, the
action's feedback and /push/markers; the `DdsDriver` sends the /push/command and waits for its
/push/result and the frame after it; `RemotePpe` waits for the PPE's /push/pcom stamped like
that mask (falling back to the VCOM, logged). A rejected or failed push, a timeout, a lost mask,
masks that stop coming, or an object that moved more than the pushes explain (`planning.surprise`)
ends the episode FAILED with that reason and its code (`planning.causes`, the status' `cause`);
a cancel or a newer goal ends it after the push in flight, and the next episode starts from the
frame after that push.

Every PushCommand carries an id unique across processes (`push_perception.command_id`) and the
goal id; a PushResult for an id this planner did not issue is ignored (debug log).

Parameters of the planner config (CONFIG_DOCS) and `goal_hold_timeout` can be set at run time
(validated, applied from the next decision); the others are read-only.
"""
from __future__ import annotations

import dataclasses
import math
import threading
import time
import traceback

import numpy as np
from geometry_msgs.msg import PointStamped, PoseStamped
from push_msgs.action import PushToPose
from push_msgs.msg import PlannerStatus, PushCommand, PushResult
from rcl_interfaces.msg import SetParametersResult
from std_msgs.msg import Float64
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.executors import MultiThreadedExecutor
from visualization_msgs.msg import MarkerArray

from push_perception.command_id import CommandIds
from push_perception.contact_kernels import warm as warm_contact_kernels
from push_perception.contract import PLANE_HEIGHT, TABLE_FRAME
from push_perception.geometry import mask_state
from push_perception.qos import LATCHED, RELIABLE, REQUESTS
from push_perception.ros_io import stamp_ns
from push_perception.threaded_node import ThreadedNode
from push_perception.transforms import quaternion_from_yaw, yaw_from_quaternion
from push_planner.models.cap import load_cap
from push_planner.models.fde import load_fde
from push_planner.models.weights import default_model_path
from push_planner.nodes.dds_driver import DdsDriver, Preempted, RemotePpe
from push_planner.nodes.markers import decision_markers
from push_planner.nodes.observations import Observations
from push_planner.nodes.push_action import PushToPoseServer
from push_planner.nodes.ros_common import param, run_node
from push_planner.planning.causes import (CAUSE_CANCELED, CAUSE_GOAL_REFUSED, CAUSE_INTERNAL_ERROR, CAUSE_NONE,
                                          CAUSE_OUT_OF_VIEW, CAUSE_PREEMPTED, CAUSE_TIMEOUT)
from push_planner.planning.episode_loop import EpisodeListener, run_episode
from push_planner.planning.goal import Goal, validate_goal
from push_planner.planning.lookahead import SearchConfig
from push_planner.planning.goal_requests import (CANCELED, FAILED, PREEMPTED, REJECTED, SUCCEEDED,
                                                 GoalRequest, episode_config, is_repeat,
                                                 relative_goal, waiting_for)
from push_planner.planning.pose_tracker import PoseTracker
from push_planner.planning.stage2 import check_fde
from push_planner.planning.presets import DEFAULT_PLANNER, PRESETS, preset_config
from push_planner.planning.surprise import MOVE_TOLERANCE
from push_planner.planning.tipping import height_problem
from push_planner.planning.two_stage import OUTCOME_REJECTED, OUTCOME_SUCCEEDED, PlannerConfig, TwoStagePlanner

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
    'stage1_approach': 'stage-1 pushes start this far before the first contact (m)',
    'stage1_lateral_offset': 'stage 1 also tries lines 1, 2, .. stage1_lateral_lines times this far beside '
                             'the PCOM and takes one by its FDE prediction (stage1_choice) (m); 0 = off',
    'stage1_lateral_lines': 'stage 1: lines tried on each side of the one through the PCOM',
    'stage1_choice': "stage 1: of those lines, 'cost' takes the one whose predicted pose has the lowest "
                     "look-ahead cost-to-go, 'turn' the one whose predicted turn helps the goal yaw most, "
                     "'lookahead' the one the look-ahead search over sequences from it ranks best",
    'stage1_lookahead_after': "stage 1: from this many pushes on, its lines are ranked by the look-ahead "
                              "whatever stage1_choice says (0: never)",
    'stage1_yaw_distance': 'stage 1: farther from the goal than this, its choice weighs the yaw error by '
                           'this / position error (m); 0 = off',
    'stage1_min_incidence': 'stage 1: only lines that meet the contact normal at cos >= this (grazing '
                            "ones dropped, as in stage 2's candidates); 0 = keep every line",
    'stage1_side_directions_deg': 'stage 1: those lines also on directions turned 1, 2, .. '
                                  "stage1_side_directions times this far to either side of the goal's (deg); 0 = off",
    'stage1_side_directions': 'stage 1: side directions on each side of the goal direction',
    'track_yaw': 'orientation error from the yaw tracked mask to mask, modulo the detected symmetry',
    'push_memory': "with track_yaw: correct the FDE near this episode's pushes by what they did",
    'push_memory_angle_deg': 'push memory: a stored push whose direction differs by this much weighs '
                             'exp(-1/2) (deg)',
    'pcom_fit': "with track_yaw: plan with the PCOM that makes the FDE best explain this episode's "
                'pushes (posterior mean on a grid inside the object, the PPE estimate as prior)',
    'stage2_search': "stage 2: 'subgoal' (the paper's one-step search) or 'lookahead' (beam search)",
    'lookahead_depth': 'look-ahead: pushes per searched sequence',
    'lookahead_beam': 'look-ahead: predicted states expanded per depth',
    'lookahead_branch': 'look-ahead: uniform pushes tried from each expanded state',
    'lookahead_uniform_roots': 'look-ahead: uniform first pushes added to the sampled candidates',
    'stage2_short_pushes': 'look-ahead: also tries each first push stopped at 1/2 .. 1/2^this of its travel '
                           'beyond the first contact (a goal region tighter than 5 cm / 10 deg sets 2); 0 = off',
    'lookahead_target_position': 'look-ahead: position error it aims for (m, inside the goal region)',
    'lookahead_target_orientation_deg': 'look-ahead: orientation error it aims for (deg)',
    'lookahead_push_rotation_deg': 'cost-to-go (look-ahead and stage 1): yaw error counted as one push, '
                                   f'as {SearchConfig.per_push_translation * 100:g} cm of position is (deg)',
    'seed': 'seed of the candidate sampling (reset for every goal)',
    'object_height': 'object height (m): pushes that would tip it over are never chosen; /push/object_height '
                     '(std_msgs/Float64, the RGB-D camera\'s measurement) replaces it; 0 = unknown, no check',
    'tip_friction': "tipping check: the table's friction coefficient against the object",
    'tip_margin': 'tipping check: a push is safe when its lever (centre of mass to the leading edge along '
                  'the push) exceeds tip_friction x the contact height by this (m)',
    'tip_spread_deg': 'tipping check: levers along the push and along directions turned this far either way '
                      "(the pusher's friction and the object's turn during the push) (deg)",
    'tip_pcom_radius': 'tipping check: a push must be safe for every centre of mass this close to the PCOM '
                       'estimate (m); 0 = the estimate alone. 0.01 refuses pushes rather than risk a '
                       'tip-over where the estimate cannot tell (docs/RESULTS.md, tall-cautious)',
}


class Canceled(Exception):
    """The action goal was cancelled: no further push."""


STATUS_OUTCOMES = {SUCCEEDED: PlannerStatus.OUTCOME_SUCCEEDED, FAILED: PlannerStatus.OUTCOME_FAILED,
                   REJECTED: PlannerStatus.OUTCOME_REJECTED, PREEMPTED: PlannerStatus.OUTCOME_PREEMPTED,
                   CANCELED: PlannerStatus.OUTCOME_CANCELED}


class Planner(ThreadedNode):
    def __init__(self):
        super().__init__('planner')
        planner = str(param(self, 'planner', DEFAULT_PLANNER,
                            f"planner preset: {' or '.join(PRESETS)} (the paper's method); the "
                            'parameters below override single fields of it', read_only=True))
        defaults = preset_config(planner)
        values = {f.name: param(self, f.name, getattr(defaults, f.name), CONFIG_DOCS[f.name])
                  for f in dataclasses.fields(PlannerConfig)}
        self._config = PlannerConfig(**values)
        self._config.check()
        cap_path = param(self, 'cap_path', default_model_path('cap.pt'), 'CAP weights (.pt + .json)',
                         read_only=True)
        fde_path = param(self, 'fde_path', default_model_path('fde.pt'), 'FDE weights (.pt + .json)',
                         read_only=True)
        self._result_timeout = float(param(self, 'result_timeout', 30.0,
                                           'an episode fails if a PushResult takes longer (s)', read_only=True))
        self._frame_timeout = float(param(self, 'frame_timeout', 5.0,
                                          'an episode fails if the mask after a push takes longer (s)',
                                          read_only=True))
        self._pcom_timeout = float(param(self, 'pcom_timeout', 1.0,
                                         'wait this long for the PPE after a push, then use the VCOM (s)',
                                         read_only=True))
        self._ppe_start_timeout = float(param(self, 'ppe_start_timeout', 5.0,
                                              "wait this long for the PPE's first estimate of a new "
                                              'episode before the first push (s); 0 = do not wait',
                                              read_only=True))
        self._mask_timeout = float(param(self, 'mask_timeout', 5.0, 'an episode fails if no mask '
                                         'came for this long before a push (s)', read_only=True))
        self._move_tolerance = float(param(self, 'move_tolerance', MOVE_TOLERANCE,
                                           'an episode fails if the object moved this much more than '
                                           'the last push explains (m)', read_only=True))
        self._speed = float(param(self, 'push_speed', 0.0, "pusher speed (m/s); 0 = the driver's default",
                                  read_only=True))
        self._hold_timeout = float(param(self, 'goal_hold_timeout', 30.0,
                                         'a goal that arrives before the graph is ready is held this '
                                         'long (s) before it is refused'))
        plane_height = float(param(self, 'plane_height', PLANE_HEIGHT,
                                   'table-plane height (m) of the camera model (as perception)', read_only=True))
        self._cap, self._fde = load_cap(cap_path), check_fde(load_fde(fde_path))
        self.get_logger().info(f'CAP from {cap_path}, FDE from {fde_path}')
        warm_contact_kernels()           # compiled now, not during the first decision
        self._cond = threading.Condition()
        self._tracker = PoseTracker()
        self._tracked_key = None
        self._pose_msg: PoseStamped | None = None
        self._obs = Observations(self, plane_height, int(param(self, 'frame_buffer', 16,
                                 'masks and object states kept for matching', read_only=True)),
                                 lock=self._cond, on_update=self._publish_pose)
        self.frames = self._obs.frames
        self.results: dict[int, tuple[PushResult, int]] = {}   # by id: (result, frames.count then)
        self.pcoms: dict[int, np.ndarray] = {}                  # by mask stamp
        self.pcom_count = 0            # PCOM estimates received so far
        self.goal_pcom_count = 0       # ... when the current episode started
        self._last_pcom: np.ndarray | None = None
        self._goal_count = 0
        self._next: GoalRequest | None = None         # the newest goal, held or about to start
        self._current: GoalRequest | None = None      # the goal of the running episode
        self._last: GoalRequest | None = None         # the goal of the last episode that ended
        self._episode: TwoStagePlanner | None = None
        self._errors = (math.nan, math.nan)           # of the running episode's last decision
        self._feedback = {}                           # GoalRequest id() -> publish_feedback
        self.shutting_down = False
        self.pcom_floor = 0            # stamp of the frame after the push in flight at a new goal
        self._ids = CommandIds()
        self._goal_id = 0              # the goal of the running episode
        self._status_pub = self.create_publisher(PlannerStatus, '/push/status', REQUESTS)
        self._command_pub = self.create_publisher(PushCommand, '/push/command', RELIABLE)
        self._pose_pub = self.create_publisher(PoseStamped, '/push/object_pose', LATCHED)
        self._marker_pub = self.create_publisher(MarkerArray, '/push/markers', RELIABLE)
        # Goals in their own group: masks being measured do not hold them up (none is dropped).
        self.create_subscription(PoseStamped, '/push/goal', self._on_goal, REQUESTS,
                                 callback_group=MutuallyExclusiveCallbackGroup())
        self.create_subscription(PushResult, '/push/result', self._on_result, RELIABLE)
        self.create_subscription(PointStamped, '/push/pcom', self._on_pcom, RELIABLE)
        self._measured_height: float | None = None    # /push/object_height, over object_height
        self.create_subscription(Float64, '/push/object_height', self._on_object_height, RELIABLE)
        self._action = PushToPoseServer(self)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._worker = threading.Thread(target=self._work, name='planner_episodes', daemon=True)
        self._worker.start()

    # ---- callbacks (executor threads) -------------------------------------------------------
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
            self._last_pcom = np.array([msg.point.x, msg.point.y])
            self.pcoms[stamp_ns(msg.header.stamp)] = self._last_pcom
            self.pcom_count += 1
            while len(self.pcoms) > 32:
                self.pcoms.pop(next(iter(self.pcoms)))
            self._cond.notify_all()

    def _on_object_height(self, msg: Float64) -> None:
        reason = height_problem(msg.data)
        if reason:
            self.get_logger().warning(f'object height ignored: {reason}', throttle_duration_sec=5.0)
            return
        with self._cond:
            self._measured_height = float(msg.data)

    def _with_height(self, config: PlannerConfig) -> PlannerConfig:
        """config with the measured object height, once /push/object_height gave one (under the lock)."""
        if self._measured_height is None:
            return config
        return dataclasses.replace(config, object_height=self._measured_height)

    def _track(self):
        """The tracked pose of the newest frame (under the lock); None without camera or object."""
        frame = self.frames.latest()
        if frame is None or self._obs.camera is None:
            return None
        # a mask's state can come again with the same stamp, valid this time (perception had no
        # camera model for it, the driver republished it): track it again then
        if (frame.stamp, frame.state.valid) != self._tracked_key:
            self._tracked_key = (frame.stamp, frame.state.valid)
            pose = self._tracker.update(frame.mask, frame.state, self._obs.camera)
            if pose is not None and pose.reason:
                self.get_logger().info(f'object pose: new track {pose.track} ({pose.reason}): yaw 0 '
                                       f'at ({pose.x:.3f}, {pose.y:.3f})')
            if pose is not None:
                msg = PoseStamped()
                msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(frame.stamp, 1_000_000_000)
                msg.header.frame_id = TABLE_FRAME
                msg.pose.position.x, msg.pose.position.y = pose.x, pose.y
                o = msg.pose.orientation
                o.x, o.y, o.z, o.w = quaternion_from_yaw(pose.yaw)
                self._pose_msg = msg
                self._pose_pub.publish(msg)
        return self._tracker.pose if frame.state.valid else None

    def _publish_pose(self) -> None:
        with self._cond:
            self._track()

    def _on_goal(self, msg: PoseStamped) -> None:
        q, p = msg.pose.orientation, msg.pose.position
        request = GoalRequest(Goal(p.x, p.y, yaw_from_quaternion(q.x, q.y, q.z, q.w)), 'topic',
                              received=time.monotonic())
        self.submit(request, msg.header.frame_id)

    def submit(self, request: GoalRequest, frame: str, feedback=None) -> None:
        """Queue a goal (preempting the held or running one), or end it at once as REJECTED."""
        goal = request.goal
        with self._cond:
            reason = validate_goal(goal.x, goal.y, goal.yaw, frame)
            if not reason:
                try:
                    episode_config(self._config, request)
                except ValueError as err:
                    reason = f'bad tolerances: {err}'
            if not reason and is_repeat(request, self._next or self._current, self._last):
                self.get_logger().debug('goal repeated: nothing changes')
                return
            self._goal_count += 1
            request.goal_id = self._goal_count
            if reason:
                self.get_logger().warning(f'goal {request.goal_id} rejected: {reason}')
                self._finish(request, REJECTED, CAUSE_GOAL_REFUSED, reason)
                return
            if feedback is not None:
                self._feedback[id(request)] = feedback
            if self._next is not None:
                self._finish(self._next, PREEMPTED, CAUSE_PREEMPTED, f'preempted by goal {request.goal_id}')
            self.get_logger().info(f'goal {request.goal_id} ({request.source}): ({goal.x:.3f}, {goal.y:.3f}) m, '
                                   f'yaw {math.degrees(goal.yaw):.1f} deg')
            self._next = request
            self.pcom_floor = 0
            self._cond.notify_all()

    def request_cancel(self, request: GoalRequest) -> None:
        with self._cond:
            request.cancel_requested = True
            self._cond.notify_all()

    def _on_set_parameters(self, params) -> SetParametersResult:
        fields = {f.name for f in dataclasses.fields(PlannerConfig)}
        changes = {p.name: p.value for p in params if p.name in fields}
        hold = next((float(p.value) for p in params if p.name == 'goal_hold_timeout'), None)
        if hold is not None and not (math.isfinite(hold) and hold >= 0):
            return SetParametersResult(successful=False, reason='goal_hold_timeout must be >= 0 (s)')
        with self._cond:
            try:
                config = dataclasses.replace(self._config, **changes)
                config.check()
                episode = self._current and self._with_height(episode_config(config, self._current))
            except (TypeError, ValueError) as err:
                return SetParametersResult(successful=False, reason=str(err))
            self._config = config
            if self._episode is not None and episode:
                self._episode.config = episode          # from its next decision
            if hold is not None:
                self._hold_timeout = hold
        if changes:
            self.get_logger().info(f'parameters set: {changes}')
        return SetParametersResult(successful=True)

    # ---- episodes (worker thread) -----------------------------------------------------------
    def _next_ready(self) -> GoalRequest | None:
        """The newest goal once the graph is ready for it (None on shutdown); refuses a goal held
        past goal_hold_timeout and ends a cancelled one."""
        told, told_at = None, 0.0
        with self._cond:
            while not self.shutting_down:
                request = self._next
                if request is None:
                    self._cond.wait(0.5)
                    continue
                if request.cancel_requested:
                    self._next = None
                    self._finish(request, CANCELED, CAUSE_CANCELED, 'cancelled before it started')
                    continue
                frame = self.frames.latest()
                missing = waiting_for(self._obs.camera is not None, frame and frame.state,
                                      self.count_publishers('/push/pcom') > 0)
                if not missing:
                    self._next, self._current = None, request
                    return request
                held = time.monotonic() - request.received
                if held > self._hold_timeout:
                    self._next = None
                    self._finish(request, REJECTED, CAUSE_TIMEOUT, f'the graph was not ready within '
                                 f'{self._hold_timeout:.0f} s: no {", no ".join(missing)}')
                    continue
                text = f'goal held: waiting for {", ".join(missing)}'
                if text != told:
                    self.get_logger().info(f'goal {request.goal_id}: {text}')
                if text != told or time.monotonic() - told_at >= 1.0:    # again each second
                    told, told_at = text, time.monotonic()
                    self._status(request, PlannerStatus.STAGE_IDLE, PlannerStatus.OUTCOME_NONE, text)
                self._cond.wait(0.2)
        return None

    def _work(self) -> None:
        while True:
            request = self._next_ready()
            if request is None:
                return
            try:
                self._run(request)
            except Preempted:
                with self._cond:
                    if self.shutting_down:
                        return
                    newer = self._next.goal_id if self._next else 0
                self.get_logger().info(f'goal {request.goal_id} preempted by goal {newer}')
                self._finish(request, PREEMPTED, CAUSE_PREEMPTED, f'preempted by goal {newer}', self._errors)
            except Canceled:
                self.get_logger().info(f'goal {request.goal_id} cancelled')
                self._finish(request, CANCELED, CAUSE_CANCELED,
                             f'cancelled after {sum(request.pushes.values())} pushes', self._errors)
            except Exception as err:     # a planner bug ends this episode, never the worker
                self.get_logger().error(f'goal {request.goal_id} failed on an unexpected error:\n'
                                        f'{traceback.format_exc()}')
                self._finish(request, FAILED, CAUSE_INTERNAL_ERROR, f'internal error: {type(err).__name__}: {err}',
                             self._errors)
            finally:
                with self._cond:
                    self._current, self._episode, self._last = None, None, request

    def wait(self, get, timeout: float, preemptible: bool = True):
        """get() under the lock until it is not None or timeout s pass (None); Preempted on a new
        goal (when preemptible) or on shutdown."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                if (preemptible and self._next is not None) or self.shutting_down:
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

    def _run(self, request: GoalRequest) -> None:
        self._errors = (math.nan, math.nan)
        with self._cond:
            frame, camera = self.frames.latest(), self._obs.camera
            pose = self._track()
            config = self._with_height(episode_config(self._config, request))
            self.goal_pcom_count = self.pcom_count
            self._goal_id = request.goal_id
        if pose is None:
            self._finish(request, FAILED, CAUSE_OUT_OF_VIEW, 'the object is not tracked in the latest mask')
            return
        goal = relative_goal(request.goal, pose.yaw)
        planner = TwoStagePlanner(self._cap, self._fde, camera, config)
        with self._cond:
            self._episode = planner
        driver = DdsDriver(self, frame, camera, self._result_timeout, self._frame_timeout,
                           self._mask_timeout, self._move_tolerance)
        ppe = RemotePpe(self, self._ppe_start_timeout, self._pcom_timeout)
        result = run_episode(driver, planner, ppe, goal, frame, _EpisodeListener(self, request, camera))
        last = result.decisions[-1] if result.decisions else None
        with self._cond:
            if self._next is not None and last is not None and not last.done:
                raise Preempted()                # the push in flight ended badly after a newer goal
        if result.outcome == OUTCOME_REJECTED:
            self._finish(request, REJECTED, result.cause, result.reason)
        elif not last.done:       # ended by the driver, a lost mask or the step cap
            self.get_logger().warning(f'goal {request.goal_id} failed: {result.reason}')
            uncounted = planner.total_steps - result.pushes
            self._finish(request, FAILED, result.cause, result.reason, decision_errors(last),
                         last.step - uncounted, result.pushes)
        else:                     # the listener published the final status
            self.get_logger().info(f'goal {request.goal_id} ended after {result.pushes} pushes: {result.reason}')
            outcome = SUCCEEDED if last.outcome == OUTCOME_SUCCEEDED else FAILED
            self._finish(request, outcome, result.cause, result.reason, decision_errors(last), publish=False)

    # ---- outputs ----------------------------------------------------------------------------
    def driver_up(self) -> bool:
        """Whether a driver takes commands: it publishes /push/result once it does."""
        return self.count_publishers('/push/result') >= 1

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

    def _finish(self, request: GoalRequest, outcome: str, cause: int, reason: str, errors=None, step: int = 0,
                total: int = 0, publish: bool = True) -> None:
        """End a request (cause: causes.CAUSE_*): its last status (unless the listener published
        it) and the action result."""
        if publish:
            self._status(request, PlannerStatus.STAGE_DONE, STATUS_OUTCOMES[outcome], reason, step,
                         total, errors and (errors[0], errors[1], False), cause)
        self._feedback.pop(id(request), None)
        request.finish(outcome, cause, reason, errors)

    def _status(self, request: GoalRequest, stage: int, outcome: int, reason: str,
                step: int = 0, total: int = 0, errors: tuple | None = None, cause: int = CAUSE_NONE) -> None:
        msg = PlannerStatus()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = TABLE_FRAME
        msg.goal_id, msg.stage, msg.outcome, msg.reason = request.goal_id, stage, outcome, reason
        msg.cause = int(cause)
        msg.step, msg.total_steps = int(step), int(total)
        if errors is not None:
            msg.position_error, msg.orientation_error = float(errors[0]), float(errors[1])
            msg.orientation_ambiguous = bool(errors[2])
        else:
            msg.position_error = msg.orientation_error = float('nan')
        goal = request.goal
        msg.goal.x, msg.goal.y, msg.goal.theta = float(goal.x), float(goal.y), float(goal.yaw)
        self._status_pub.publish(msg)

    def publish_feedback(self, request: GoalRequest, d, step: int, total: int) -> None:
        """The action's feedback for a decision (nothing for a /push/goal request)."""
        send = self._feedback.get(id(request))
        if send is None:
            return
        fb = PushToPose.Feedback(stage=d.stage, step=int(step), total_steps=int(total),
                                 position_error=float(d.position_error),
                                 orientation_error=float(d.orientation_error))
        with self._cond:
            if self._pose_msg is not None:
                fb.object_pose = self._pose_msg
            pcom = self._last_pcom
        fb.pcom.header.frame_id = TABLE_FRAME
        fb.pcom.header.stamp = self.get_clock().now().to_msg()
        if pcom is not None:
            fb.pcom.point.x, fb.pcom.point.y = float(pcom[0]), float(pcom[1])
        send(fb)

    def publish_markers(self, goal_contour, frame, d, pcom) -> None:
        self._marker_pub.publish(decision_markers(self.get_clock().now().to_msg(), goal_contour,
                                                  frame.state.contour, frame.state.vcom, d, pcom))

    def destroy_node(self):
        with self._cond:
            self.shutting_down = True
            self._cond.notify_all()
        self._worker.join(timeout=5.0)
        self._action.destroy()
        return super().destroy_node()


class _EpisodeListener(EpisodeListener):
    """Per decision of an episode: a /push/status, the action's feedback, /push/markers; a
    requested cancel ends the episode before the next push; pushes are counted per stage."""

    def __init__(self, node: Planner, request: GoalRequest, camera):
        self.node, self.request, self.camera = node, request, camera
        self.goal_contour = None

    def on_start(self, planner, frame) -> None:
        self.planner = planner
        self.goal_contour = mask_state(planner.goal_mask, self.camera).contour
        if self.node._ppe_start_timeout > 0:
            err = planner.errors(frame.mask, frame.state)
            self.node._status(self.request, PlannerStatus.STAGE_TRANSLATE, PlannerStatus.OUTCOME_NONE,
                              "waiting for the PPE's first estimate",
                              errors=(err.position, err.orientation, err.ambiguous))

    def on_decision(self, d, frame, pcom) -> None:
        self.node._errors = (d.position_error, d.orientation_error)
        if self.request.cancel_requested and not d.done:
            raise Canceled()
        executed = self.planner.total_steps - (0 if d.done else 1)     # d's own push not yet
        step = d.step if d.done else d.step - 1
        self.node._status(self.request, d.stage, d.outcome, d.reason, step, executed, decision_errors(d),
                          d.cause)
        self.node.publish_feedback(self.request, d, step, executed)
        self.node.publish_markers(self.goal_contour, frame, d, pcom)

    def on_push(self, decision, report, pcom_seconds: float) -> None:
        if report.executed:
            self.request.pushes[decision.stage] += 1


def decision_errors(d) -> tuple[float, float, bool]:
    """(position m, |orientation| rad, ambiguous) of a decision, for a status."""
    return d.position_error, d.orientation_error, d.ambiguous


def main(args=None):
    run_node(Planner, 'planner', args, lambda: MultiThreadedExecutor(num_threads=4))


if __name__ == '__main__':
    main()
