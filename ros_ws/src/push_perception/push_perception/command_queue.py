"""The command side of the driver contract (docs/INTERFACES.md), shared by every driver here (the
sim and push_ur): commands wait in a bounded queue and run in order on one worker thread, and
each gets exactly one PushResult.

A command is REJECTED on arrival when `command_gate` refuses it, when the driver's own `check`
gives a reason, when the queue is full, or when checking it raised; just before it runs the gate
is asked again, so a command that waited through a reset is refused too; a command whose
`execute` raises ends FAILED with the exception. A reset takes `exclusive()`: it waits for the
push in flight and goes before the next queued command, then `mark_reset()` moves the time before
which commands are refused (a driver's start counts as a reset).
"""
from __future__ import annotations

import contextlib
import queue
import threading
import time

from push_msgs.msg import PushCommand, PushResult

from push_perception.command_gate import check_command
from push_perception.contract import TABLE_FRAME
from push_perception.ros_io import stamp_ns


def result_for(msg: PushCommand, status: int, reason: str = '') -> PushResult:
    """A result echoing the command's id, goal, stamp and segment."""
    result = PushResult(id=msg.id, goal_id=msg.goal_id, command_stamp=msg.header.stamp,
                        start=msg.start, end=msg.end, status=status, reason=reason)
    result.header.frame_id = TABLE_FRAME
    return result


class CommandQueue:
    """`on_command` from the /push/command callback, `run()` on the worker thread.

    execute(msg) -> PushResult runs one command under `lock` (the driver's world or execution
    lock); publish(result) sends a result, which the queue stamps and logs first; check(msg) ->
    str is the driver's own refusal reason on arrival ('' to accept); speed_of(msg), when given,
    the speed the log line names.
    """

    def __init__(self, node, depth: int, max_age: float, execute, publish, check=None,
                 lock: threading.Lock | None = None, speed_of=None):
        self._node, self._max_age = node, max_age
        self._execute, self._send, self._check, self._speed_of = execute, publish, check, speed_of
        self._queue: queue.Queue = queue.Queue(maxsize=max(1, depth))
        self.lock = lock or threading.Lock()
        self._reset_first = threading.Lock()       # held by a reset while it waits for `lock`
        self._running = True
        self.last_reset_ns = self._now()

    def _now(self) -> int:
        return self._node.get_clock().now().nanoseconds

    def _publish(self, msg: PushCommand, result: PushResult) -> None:
        result.header.stamp = self._node.get_clock().now().to_msg()
        self._send(result)
        verdict = {PushResult.EXECUTED: 'executed', PushResult.REJECTED: 'rejected',
                   PushResult.FAILED: 'failed'}[result.status]
        s, e = msg.start, msg.end
        speed = f' at {self._speed_of(msg):.3f} m/s' if self._speed_of else ''
        self._node.get_logger().info(
            f'push {msg.id} (goal {msg.goal_id}) ({s.x:.3f}, {s.y:.3f}) -> ({e.x:.3f}, {e.y:.3f}){speed} '
            f'{verdict} in {result.duration:.2f} s' + (f': {result.reason}' if result.reason else ''))

    def on_command(self, msg: PushCommand) -> None:
        try:
            refusal = self.refusal(msg)
            reason = '' if refusal or self._check is None else self._check(msg)
            if reason:
                refusal = result_for(msg, PushResult.REJECTED, reason)
            if refusal is None:
                try:
                    self._queue.put_nowait(msg)
                    return
                except queue.Full:
                    refusal = result_for(msg, PushResult.REJECTED,
                                         f'command queue full ({self._queue.maxsize} waiting)')
        except Exception as err:       # a malformed message must not take the driver down
            refusal = result_for(msg, PushResult.REJECTED, f'{type(err).__name__}: {err}')
        self._publish(msg, refusal)

    def refusal(self, msg: PushCommand) -> PushResult | None:
        """A REJECTED result if command_gate refuses the command now, else None."""
        verdict = check_command(msg.header.frame_id, stamp_ns(msg.header.stamp), self._now(),
                                self.last_reset_ns, self._max_age)
        if not verdict.reason:
            return None
        result = result_for(msg, PushResult.REJECTED, verdict.reason)
        result.world_reset = verdict.world_reset
        return result

    @contextlib.contextmanager
    def exclusive(self):
        """`lock`, taken before the next queued command (a reset waits for the push in flight)."""
        with self._reset_first:
            self.lock.acquire()
        try:
            yield
        finally:
            self.lock.release()

    def mark_reset(self) -> None:
        """The world was reset now: commands stamped before it are refused."""
        self.last_reset_ns = self._now()

    def run(self) -> None:
        """The worker loop, until stop()."""
        while self._running:
            try:
                msg = self._queue.get(timeout=0.2)
            except queue.Empty:
                continue
            t0 = time.monotonic()
            with self.exclusive():
                try:
                    result = self.refusal(msg) or self._execute(msg)
                except Exception as err:      # a broken command must not take the driver down
                    result = result_for(msg, PushResult.FAILED, f'{type(err).__name__}: {err}')
            result.duration = time.monotonic() - t0
            self._publish(msg, result)

    def stop(self) -> None:
        self._running = False
