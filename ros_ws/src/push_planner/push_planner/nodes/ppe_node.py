"""PPE node: tracks the PCOM of the current episode with the PPE's LSTM, publishes /push/pcom and
/push/pcom_covariance.

An episode starts with the first /push/status of a new goal id in stage 1 or 2 (the planner's,
whether the goal came from /push/goal or the PushToPose action; a repeated goal starts nothing):
the LSTM state is reset and the VCOM of the latest frame is published as the first estimate; if a
push was in flight when the episode started, it starts from the frame after it instead (that push
is not fed to the fresh LSTM), as the planner's does. Only results of commands seen on
/push/command since then count; others are ignored. A FAILED /push/status (e.g. the object moved
without a push) resets the LSTM: its history no longer describes the object. After every EXECUTED push (/push/result) the tracker is fed the
frame before it (the latest one when its /push/command arrived) and the frame after it (the mask
stamped PushResult.mask_stamp, or the first one after the result when that stamp is zero); frames
pair /push/mask with /push/object_state by stamp. Every estimate is a PointStamped in `table`
whose stamp is the stamp of the mask it belongs to, so the planner can match the two; beside it,
with the same stamp, the PPE's own uncertainty: a PoseWithCovarianceStamped at the same point
whose x and y variances are the PPE's sigma squared (its spread head; before the first push its
prior), the other entries zero (RViz draws it as an ellipse). Both topics are latched
(TRANSIENT_LOCAL, depth 1): a transient-local subscriber that matches late gets the latest estimate.

Model files: parameter model_path; by default `<models>/ppe.pt` where <models> is $PUSH_MODELS_DIR
if set, else the repository's models/ folder found from this package's source.
"""
from __future__ import annotations

import time

from geometry_msgs.msg import PointStamped, PoseWithCovarianceStamped
from push_msgs.msg import PlannerStatus, PushCommand, PushResult
from rclpy.node import Node

from push_planner.planning.frames import update_tracker
from push_perception.contact_kernels import warm as warm_contact_kernels
from push_perception.contract import PLANE_HEIGHT, TABLE_FRAME
from push_perception.qos import LATCHED, RELIABLE
from push_perception.ros_io import stamp_ns
from push_planner.nodes.observations import Observations
from push_planner.models.ppe import PpeTracker, load_ppe
from push_planner.models.weights import default_model_path
from push_planner.nodes.ros_common import param, run_node


class PcomEstimator(Node):
    def __init__(self):
        super().__init__('ppe')
        model_path = param(self, 'model_path', default_model_path('ppe.pt'),
                           'PPE weights (.pt with its .json beside it)', read_only=True)
        plane_height = float(param(self, 'plane_height', PLANE_HEIGHT,
                                   'table-plane height (m) of the camera model (as perception)', read_only=True))
        self._after_timeout = float(param(self, 'after_mask_timeout', 5.0,
                                          'give up on a push whose mask after it has not come (s)', read_only=True))
        buffer_size = int(param(self, 'frame_buffer', 16, 'masks and object states kept for matching',
                                read_only=True))
        self._tracker = PpeTracker(load_ppe(model_path))
        self.get_logger().info(f'PPE loaded from {model_path}')
        warm_contact_kernels()           # compiled now, not during the first push's update
        self._obs = Observations(self, plane_height, buffer_size, on_update=self._drain)
        self._frames = self._obs.frames
        self._episode_started = True  # False from a goal until its initial estimate is published
        self._before = {}            # command id -> frame at command time (None: no valid one)
        self._hold = set()           # commands in flight when the goal came: the episode starts after
        self._start_after = None     # (mask stamp, arrival count) of the last such push's result
        self._goal_time = 0.0
        self._waiting = []           # (result, arrival count at result time, wall time)
        # Latched: a subscriber that joins late (or whose discovery lags) still gets the latest.
        self._pub = self.create_publisher(PointStamped, '/push/pcom', LATCHED)
        self._cov_pub = self.create_publisher(PoseWithCovarianceStamped, '/push/pcom_covariance', LATCHED)
        self._goal_id = 0            # the goal of the current episode
        self.create_subscription(PlannerStatus, '/push/status', self._on_status, RELIABLE)
        self.create_subscription(PushCommand, '/push/command', self._on_command, RELIABLE)
        self.create_subscription(PushResult, '/push/result', self._on_result, RELIABLE)

    # ---- inputs -----------------------------------------------------------------------------
    def _on_status(self, msg: PlannerStatus) -> None:
        if msg.outcome == PlannerStatus.OUTCOME_FAILED:
            self._tracker.reset()
            self._before.clear()
            self._waiting.clear()
            self.get_logger().info(f'goal {msg.goal_id} failed ({msg.reason}): PPE reset')
            return
        running = msg.stage in (PlannerStatus.STAGE_TRANSLATE, PlannerStatus.STAGE_ORIENT)
        if not running or msg.goal_id == self._goal_id:
            return
        self._goal_id = msg.goal_id
        self._tracker.reset()
        self._hold = set(self._before)
        self._before.clear()
        self._waiting.clear()
        self._start_after, self._goal_time = None, time.monotonic()
        self._episode_started = False
        self._start_episode()

    def _start_frame(self):
        """The frame to start the episode from, or None while it has not come."""
        waited = time.monotonic() - self._goal_time
        if self._hold and waited < self._after_timeout:
            return None                  # a push is still in flight: start after it
        if self._start_after is not None:
            stamp, count = self._start_after
            frame = self._frames.get(stamp) if stamp else self._frames.first_after(count)
            if frame is not None or waited < self._after_timeout:
                return frame
        return self._frames.latest()

    def _start_episode(self) -> None:
        """Publish the episode's first estimate (the VCOM) once a valid frame is there."""
        frame = self._start_frame()
        if frame is None or not frame.state.valid:
            self.get_logger().info('new episode: waiting for a valid frame for the initial PCOM',
                                   throttle_duration_sec=5.0)
            return
        self._episode_started = True
        self.get_logger().info(f'new episode: PCOM = VCOM ({frame.state.vcom[0]:.3f}, '
                               f'{frame.state.vcom[1]:.3f})')
        self._publish(frame.state.vcom, frame.stamp)

    def _on_command(self, msg: PushCommand) -> None:
        frame = self._frames.latest()
        if frame is None or not frame.state.valid:
            self.get_logger().info(f'command {msg.id}: no valid frame yet; the newest one before the '
                                   'mask after the push will be used')
            frame = None
        self._before[msg.id] = frame
        while len(self._before) > 32:
            self._before.pop(next(iter(self._before)))

    def _on_result(self, msg: PushResult) -> None:
        if msg.id in self._hold:          # the push in flight at the goal: the episode starts after it
            self._hold.discard(msg.id)
            if msg.status == PushResult.EXECUTED:
                self._start_after = (stamp_ns(msg.mask_stamp), self._frames.count)
            self._drain()
            return
        if msg.id not in self._before:
            self.get_logger().debug(f'PushResult {msg.id} ignored: no command of this episode')
            return
        if msg.status != PushResult.EXECUTED:
            self._before.pop(msg.id, None)
            return
        self._waiting.append((msg, self._frames.count, time.monotonic()))
        self._drain()

    # ---- updates ----------------------------------------------------------------------------
    def _drain(self) -> None:
        """Publish a pending initial estimate; feed every executed push whose frames have arrived, in order."""
        if not self._episode_started:
            self._start_episode()
        while self._waiting:
            result, count, since = self._waiting[0]
            stamp = stamp_ns(result.mask_stamp)
            after = self._frames.first_from(stamp) if stamp else self._frames.first_after(count)
            if after is None or self._obs.camera is None:      # wait for them (while starting up)
                if time.monotonic() - since > self._after_timeout:
                    what = 'mask after it' if after is None else 'camera model'
                    self.get_logger().warning(f'push {result.id}: no {what} within '
                                              f'{self._after_timeout:.1f} s, skipped')
                    self._waiting.pop(0)
                    continue
                return
            self._waiting.pop(0)
            self._update(result, after)

    def _update(self, result: PushResult, after) -> None:
        before = self._before.pop(result.id, None)
        if before is None:               # command seen before any frame: the newest frame before
            before = self._frames.latest_before(after.stamp)
        if before is None or not before.state.valid:
            self.get_logger().warning(f'push {result.id} skipped: no valid frame before it')
            return
        if not after.state.valid:
            self.get_logger().warning(f'push {result.id} skipped: mask after it invalid '
                                      f'({after.state.reason})')
            return
        start, end = (result.start.x, result.start.y), (result.end.x, result.end.y)
        pcom = update_tracker(self._tracker, self._obs.camera, before, after, start, end)
        rel = (pcom - after.state.vcom) * 1000
        self.get_logger().info(f'push {result.id}: PCOM ({pcom[0]:.3f}, {pcom[1]:.3f}), '
                               f'{rel[0]:+.1f}, {rel[1]:+.1f} mm from the VCOM, '
                               f'sigma {self._tracker.std * 1000:.1f} mm, {self._tracker.steps} pushes')
        self._publish(pcom, after.stamp)

    def _publish(self, point, stamp: int) -> None:
        msg = PointStamped()
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(int(stamp), 1_000_000_000)
        msg.header.frame_id = TABLE_FRAME
        msg.point.x, msg.point.y = float(point[0]), float(point[1])
        self._pub.publish(msg)
        cov = PoseWithCovarianceStamped()
        cov.header = msg.header
        cov.pose.pose.position.x, cov.pose.pose.position.y = msg.point.x, msg.point.y
        cov.pose.pose.orientation.w = 1.0
        variance = float(self._tracker.std) ** 2
        cov.pose.covariance[0] = cov.pose.covariance[7] = variance
        self._cov_pub.publish(cov)


def main(args=None):
    run_node(PcomEstimator, 'ppe', args)


if __name__ == '__main__':
    main()
