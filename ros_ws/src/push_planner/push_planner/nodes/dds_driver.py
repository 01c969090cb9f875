"""The DDS side of `episode_loop.run_episode`: pushes over /push/command and /push/result, the
frame after each from /push/mask + /push/object_state, and the PCOM from the PPE node's /push/pcom.

Both wait through the planner node's `wait(get, timeout, preemptible)`, which returns get()'s
first value that is not None (None after timeout s) and, when preemptible, raises `Preempted`
once a newer goal has arrived.
"""
from __future__ import annotations

import time

import numpy as np
from push_msgs.msg import PushResult

from push_perception.ros_io import stamp_ns
from push_planner.planning.causes import CAUSE_DISTURBED, CAUSE_NONE, CAUSE_REJECTED_PUSH, CAUSE_TIMEOUT
from push_planner.planning.episode_loop import PushReport
from push_planner.planning.frames import Frame
from push_planner.planning.surprise import measured_turn, unexplained_motion


class Preempted(Exception):
    """A newer goal arrived while waiting."""


class DdsDriver:
    """Publishes each push as a PushCommand, waits for its PushResult and the frame after it.

    A push in flight is never abandoned: a newer goal (Preempted) is only raised once its result
    and the frame after it are in (or their timeouts passed), so the next episode starts from a
    frame that shows what the push did. Before each push a driver must publish /push/result
    (it does once it takes commands) and the latest frame must be fresh (a mask
    within `mask_timeout` s) and show the object where the episode last saw it; after each push the
    object must not have moved farther than the push explains (`planning.surprise`).
    """

    def __init__(self, node, frame: Frame, camera, result_timeout: float, frame_timeout: float,
                 mask_timeout: float, move_tolerance: float):
        self.node, self.frame, self.camera = node, frame, camera
        self.result_timeout, self.frame_timeout = result_timeout, frame_timeout
        self.mask_timeout, self.move_tolerance = mask_timeout, move_tolerance

    def _before_push(self) -> tuple[str, int] | None:
        """(why, cause) when the episode cannot go on to the next push (None when it can); under
        the node's lock."""
        age = time.monotonic() - self.node.last_mask_time()
        if age > self.mask_timeout:
            return (f'no mask for {age:.1f} s (mask_timeout {self.mask_timeout:.1f} s): the driver stopped '
                    'publishing', CAUSE_TIMEOUT)
        latest = self.node.frames.latest()
        moved = unexplained_motion(self.frame.state, latest.state, 0.0, self.move_tolerance) if latest else ''
        return (moved, CAUSE_DISTURBED) if moved else None

    def push(self, start, end) -> PushReport:
        node = self.node
        node.wait(lambda: True, 0.0)            # Preempted if a newer goal came during the decision
        problem = node.wait(self._before_push, 0.0)
        if problem:
            return PushReport(False, problem=problem[0], cause=problem[1])
        if node.wait(lambda: True if node.driver_up() else None, self.result_timeout) is None:
            return PushReport(False, problem=f'no driver (no /push/result publisher) within '
                                             f'{self.result_timeout:.1f} s', cause=CAUSE_TIMEOUT)
        cid = node.publish_command(start, end)
        got = node.wait(lambda: node.results.pop(cid, None), self.result_timeout, preemptible=False)
        if got is None:
            return PushReport(False, problem=f'no PushResult for push {cid} within '
                                             f'{self.result_timeout:.1f} s', cause=CAUSE_TIMEOUT)
        result, count = got
        if result.status != PushResult.EXECUTED:
            kind = 'rejected' if result.status == PushResult.REJECTED else 'failed'
            return PushReport(result.status == PushResult.FAILED, cause=CAUSE_REJECTED_PUSH,
                              problem=f'push {cid} {kind} by the driver: {result.reason}')
        stamp = stamp_ns(result.mask_stamp)
        frames = node.frames
        frame = node.wait(lambda: frames.first_from(stamp) if stamp else frames.first_after(count),
                          self.frame_timeout, preemptible=False)
        if frame is None:
            return PushReport(True, problem=f'no mask after push {cid} within {self.frame_timeout:.1f} s',
                              cause=CAUSE_TIMEOUT)
        node.push_settled(frame)
        length = float(np.hypot(end[0] - start[0], end[1] - start[1]))
        moved = unexplained_motion(self.frame.state, frame.state, length, self.move_tolerance)
        if moved:       # a turning object's VCOM swings about the contact: measure the turn
            moved = unexplained_motion(self.frame.state, frame.state, length, self.move_tolerance,
                                       measured_turn(self.frame.mask, frame.mask, self.camera))
        self.frame = frame
        return PushReport(True, frame, problem=moved, cause=CAUSE_DISTURBED if moved else CAUSE_NONE)

    def stop(self) -> None:
        """Nothing is in flight once run_episode returns."""


class RemotePpe:
    """The PPE node's estimate for each frame's stamp; the VCOM when it does not come in time."""

    def __init__(self, node, start_timeout: float, pcom_timeout: float):
        self.node = node
        self.start_timeout, self.pcom_timeout = start_timeout, pcom_timeout

    def reset(self, frame: Frame) -> np.ndarray:
        """Waits for the PPE's first estimate of the episode (it then has the episode's frames):
        one received after the goal, stamped no earlier than the frame after a push that was in
        flight when the goal came (the PPE starts the episode there too)."""
        node = self.node
        if self.start_timeout > 0:
            def started():
                fresh = node.pcom_count > node.goal_pcom_count
                return True if fresh and max(node.pcoms, default=-1) >= node.pcom_floor else None
            started = node.wait(started, self.start_timeout)
            if started is None:
                node.get_logger().warning(f'no PCOM from the PPE within {self.start_timeout:.1f} s; '
                                          'starting without it')
        return np.asarray(frame.state.vcom, float)

    def update(self, before: Frame, after: Frame, start, end) -> np.ndarray:
        pcom = self.node.wait(lambda: self.node.pcoms.get(after.stamp), self.pcom_timeout)
        if pcom is None:
            self.node.get_logger().warning(f'no PCOM for the mask stamped {after.stamp} within '
                                           f'{self.pcom_timeout:.1f} s: using the VCOM')
            pcom = after.state.vcom
        return np.asarray(pcom, float)
