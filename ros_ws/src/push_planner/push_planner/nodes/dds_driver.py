"""The DDS side of `episode_loop.run_episode`: pushes over /push/command and /push/result, the
frame after each from /push/mask + /push/object_state, and the PCOM from the PPE node's /push/pcom.

Both wait through the planner node's `wait(get, timeout)`, which returns get()'s first value
that is not None (None after timeout s) and raises `Preempted` when a newer goal arrives.
"""
from __future__ import annotations

import numpy as np
from push_msgs.msg import PushResult

from push_planner.nodes.ros_common import stamp_ns
from push_planner.planning.episode_loop import PushReport
from push_planner.planning.frames import Frame


class Preempted(Exception):
    """A newer goal arrived while waiting."""


class DdsDriver:
    """Publishes each push as a PushCommand, waits for its PushResult and the frame after it."""

    def __init__(self, node, result_timeout: float, frame_timeout: float):
        self.node = node
        self.result_timeout, self.frame_timeout = result_timeout, frame_timeout

    def push(self, start, end) -> PushReport:
        node = self.node
        node.wait(lambda: True, 0.0)            # Preempted if a newer goal came during the decision
        cid = node.publish_command(start, end)
        got = node.wait(lambda: node.results.pop(cid, None), self.result_timeout)
        if got is None:
            return PushReport(False, problem=f'no PushResult for push {cid} within '
                                             f'{self.result_timeout:.1f} s')
        result, count = got
        if result.status != PushResult.EXECUTED:
            kind = 'rejected' if result.status == PushResult.REJECTED else 'failed'
            return PushReport(result.status == PushResult.FAILED,
                              problem=f'push {cid} {kind} by the driver: {result.reason}')
        stamp = stamp_ns(result.mask_stamp)
        frames = node.frames
        frame = node.wait(lambda: frames.first_from(stamp) if stamp else frames.first_after(count),
                          self.frame_timeout)
        if frame is None:
            return PushReport(True, problem=f'no mask after push {cid} within {self.frame_timeout:.1f} s')
        return PushReport(True, frame)

    def stop(self) -> None:
        """Nothing is in flight once run_episode returns."""


class RemotePpe:
    """The PPE node's estimate for each frame's stamp; the VCOM when it does not come in time."""

    def __init__(self, node, start_timeout: float, pcom_timeout: float):
        self.node = node
        self.start_timeout, self.pcom_timeout = start_timeout, pcom_timeout

    def reset(self, frame: Frame) -> np.ndarray:
        """Waits for the PPE's first estimate of the episode (it then has the episode's frames)."""
        node = self.node
        if self.start_timeout > 0:
            started = node.wait(lambda: True if node.pcom_count > node.goal_pcom_count else None,
                                self.start_timeout)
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
