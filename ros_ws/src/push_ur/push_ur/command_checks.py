"""What the push_ur driver checks before and while it moves the arm (no ROS here).

`check_segment` refuses a push segment before anything moves: NaN, zero length, an end outside
PUSH_WORKSPACE, a speed outside the driver's range. `check_start_clear` refuses a start on the
object (inside its contour) or closer to it than the pusher radius plus 1 mm, the sim's rule.
`ExecutionWatch` decides when a trajectory that the controller is executing has to be cancelled:
the robot program stopped, speed scaling held at 0 too long, or no answer in time.
"""
from dataclasses import dataclass

import numpy as np

from push_perception.contract import PUSH_WORKSPACE, PUSHER_RADIUS

MIN_LENGTH = 0.001          # m: shorter segments are zero length (as the sim)
START_MARGIN = 0.001        # m: a start needs pusher radius + this from the object's contour


@dataclass(frozen=True)
class SpeedRange:
    default: float = 0.05   # m/s for a command's speed 0
    low: float = 0.005      # m/s
    high: float = 0.2       # m/s

    def problem(self) -> str:
        """Why the range itself is unusable ('' when it is fine)."""
        if not (0 < self.low <= self.default <= self.high and np.isfinite(self.high)):
            return (f'push speeds must satisfy 0 < low <= default <= high, got low {self.low}, '
                    f'default {self.default}, high {self.high} m/s')
        return ''


def check_segment(start, end, speed: float, speeds: SpeedRange,
                  workspace: float = PUSH_WORKSPACE) -> tuple[str, float]:
    """(reason, speed to push at): reason '' when the segment may be pushed; speed 0 = default."""
    start = np.asarray(start, dtype=float)[:2]
    end = np.asarray(end, dtype=float)[:2]
    if not (np.all(np.isfinite(start)) and np.all(np.isfinite(end))):
        return f'NaN or infinite coordinate in start {start.tolist()} or end {end.tolist()}', 0.0
    if not np.isfinite(speed):
        return f'speed {speed} m/s is not finite', 0.0
    used = speeds.default if speed == 0.0 else float(speed)
    if not speeds.low <= used <= speeds.high:
        return (f'speed {used} m/s outside [{speeds.low}, {speeds.high}] m/s '
                '(0 = the default)'), 0.0
    length = float(np.linalg.norm(end - start))
    if length < MIN_LENGTH:
        return f'zero length segment ({length * 1e3:.2f} mm < {MIN_LENGTH * 1e3:.0f} mm)', 0.0
    for name, p in (('start', start), ('end', end)):
        if np.any(np.abs(p) > workspace):
            return (f'{name} ({p[0]:.3f}, {p[1]:.3f}) outside the workspace '
                    f'|x|, |y| <= {workspace} m'), 0.0
    return '', used


def distance_to_contour(point, contour) -> float:
    """Distance (m) from a point to the closed polygon `contour` (N,2): to its nearest edge."""
    P = np.asarray(contour, dtype=float).reshape(-1, 2)
    E = np.roll(P, -1, axis=0) - P
    w = np.asarray(point, dtype=float)[:2] - P
    t = np.clip(np.einsum('ij,ij->i', w, E) / np.maximum(np.einsum('ij,ij->i', E, E), 1e-24), 0, 1)
    return float(np.min(np.linalg.norm(w - t[:, None] * E, axis=1)))


def inside_contour(point, contour) -> bool:
    """Whether the point lies inside the closed polygon (crossing-number test)."""
    P = np.asarray(contour, dtype=float).reshape(-1, 2)
    x, y = float(point[0]), float(point[1])
    a, b = P, np.roll(P, -1, axis=0)
    crosses = (a[:, 1] > y) != (b[:, 1] > y)
    with np.errstate(divide='ignore', invalid='ignore'):
        xi = a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    return bool(np.count_nonzero(crosses & (x < xi)) % 2)


def check_start_clear(start, contour, radius: float = PUSHER_RADIUS) -> str:
    """Why the pusher may not come down at `start` next to the object's contour ('' if it may)."""
    clearance = radius + START_MARGIN
    if len(np.asarray(contour).reshape(-1, 2)) < 3:
        return ''
    gap = distance_to_contour(start, contour)
    inside = inside_contour(start, contour)
    if inside or gap < clearance:
        where = 'on the object' if inside else f'{gap * 1e3:.1f} mm from the object'
        return (f'start point ({start[0]:.3f}, {start[1]:.3f}) {where} '
                f'(the pusher needs {clearance * 1e3:.0f} mm clearance)')
    return ''


class ExecutionWatch:
    """When a running trajectory must be cancelled, from what the robot reports meanwhile.

    The trajectory lasts `duration` s at 100 % speed scaling; the controller must answer once
    `duration + margin` s of scaled time have passed (wall time weighted by the speed scaling,
    so a robot slowed to 50 % gets twice as long). Speed scaling 0 for longer than
    `hold_timeout` s, or the robot program stopping, ends it at once. Times are seconds of any
    monotonic clock; scaling is the fraction 0..1.
    """

    def __init__(self, now: float, duration: float, margin: float, hold_timeout: float,
                 scaling: float = 1.0):
        self.duration, self.margin, self.hold_timeout = duration, margin, hold_timeout
        self._last = now
        self._progress = 0.0
        self._scaling = scaling
        self._held_since = now if scaling <= 0.0 else None
        self.stopped = ''

    def scaling(self, fraction: float, now: float) -> None:
        """A new speed scaling reading (0..1)."""
        self._advance(now)
        self._scaling = min(max(float(fraction), 0.0), 1.0)
        if self._scaling <= 0.0:
            self._held_since = self._held_since if self._held_since is not None else now
        else:
            self._held_since = None

    def program_stopped(self, reason: str) -> None:
        self.stopped = self.stopped or reason

    def _advance(self, now: float) -> None:
        self._progress += max(now - self._last, 0.0) * self._scaling
        self._last = max(now, self._last)

    def check(self, now: float) -> str:
        """Why the trajectory must be cancelled now ('' while it may go on)."""
        self._advance(now)
        if self.stopped:
            return self.stopped
        if self._held_since is not None and now - self._held_since > self.hold_timeout:
            return (f'speed scaling at 0 for {now - self._held_since:.1f} s (speed_scaling_timeout '
                    f'{self.hold_timeout:.1f} s): the robot is paused or protectively stopped')
        if self._progress > self.duration + self.margin:
            return (f'controller did not answer within {self.duration + self.margin:.1f} s '
                    f'(trajectory {self.duration:.1f} s + result_margin {self.margin:.1f} s)')
        return ''
