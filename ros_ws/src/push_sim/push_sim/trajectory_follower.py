"""Following a joint trajectory with the UR10's joint motors in a PushWorld (no ROS).

What ur_robot_driver's trajectory controllers do on the robot, for the sim's `interface:=ur`
(`ur_driver_interface.py` wraps it in FollowJointTrajectory action servers):
- `parse_trajectory` maps the goal's joint names (any order) onto the arm's and checks the points;
  `check_start` refuses positions outside the joint limits and a first point far from the joints
  now; `start_delay` turns a header stamp into a delay or refuses an old one. Each refusal is a
  `TrajectoryError` with the FollowJointTrajectory error code and the reason.
- `TrajectoryFollower.step` advances one physics step of 1/240 s: it samples the trajectory
  (cubic Hermite where every point has velocities, else linear), commands the POSITION_CONTROL
  motors with that target and its feed-forward velocity (never a teleport), and checks the path
  tolerance, the contacts and, past the last point, the goal tolerance.

Speed scaling (percent, as the driver reports it): the robot executes its commands at
scaling / 100 of real speed. A scaled controller (scaled_joint_trajectory_controller,
passthrough_trajectory_controller) advances trajectory time at that rate, so the robot follows
it slower (0 = paused: the arm holds). An unscaled one (joint_trajectory_controller) advances at
full rate while the robot lags behind, which ends in PATH_TOLERANCE_VIOLATED, as on a real UR.
"""
from __future__ import annotations

import contextlib
import dataclasses
import math
import time

import numpy as np

from push_sim.world import TIME_STEP

# control_msgs/action/FollowJointTrajectory result codes
SUCCESSFUL = 0
INVALID_GOAL = -1
INVALID_JOINTS = -2
OLD_HEADER_TIMESTAMP = -3
PATH_TOLERANCE_VIOLATED = -4
GOAL_TOLERANCE_VIOLATED = -5

PATH_TOLERANCE = 0.05        # rad: default bound on |desired - actual| of a joint while moving
GOAL_TOLERANCE = 0.01        # rad: default bound on |final point - actual| at the end
GOAL_TIME_TOLERANCE = 0.5    # s of trajectory time allowed past the last point to get there
START_TOLERANCE = 0.1        # rad: a first point farther from the joints now is refused
OLD_STAMP_TOLERANCE = 0.5    # s: a header stamp older than this is OLD_HEADER_TIMESTAMP
MAX_START_DELAY = 10.0       # s: a header stamp farther in the future is refused
TIP_DEPTH_LIMIT = 0.002      # m: the pusher tip this far below the table top aborts
TABLE_FORCE_LIMIT = 50.0     # N: normal force of the arm's links on the table that aborts
OBJECT_FORCE_LIMIT = 60.0    # N: normal force of the arm (pusher) on the object that aborts
YIELD_PERIOD = 0.02          # s: run() yields the lock to other threads this often (wall time)


class TrajectoryError(ValueError):
    """A trajectory refused before anything moves: `code` is the FollowJointTrajectory code."""

    def __init__(self, code: int, reason: str):
        super().__init__(reason)
        self.code = code


@dataclasses.dataclass(frozen=True)
class Outcome:
    """How a trajectory ended: a FollowJointTrajectory error code and the reason."""

    code: int
    reason: str = ''

    @property
    def ok(self) -> bool:
        return self.code == SUCCESSFUL


@dataclasses.dataclass(frozen=True)
class Trajectory:
    """Points in the arm's joint order: times (N,) s from the start, positions (N, 6) rad,
    velocities (N, 6) rad/s or None (then the path is linear between the points)."""

    joint_names: tuple
    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray | None = None

    @property
    def duration(self) -> float:
        return float(self.times[-1])

    def from_state(self, q: np.ndarray, qdot: np.ndarray) -> Trajectory:
        """This trajectory starting at the joint state (q, qdot) at time 0 (as a controller
        starts from the robot's state), unless its first point is at time 0."""
        if self.times[0] <= 0.0:
            return self
        velocities = (None if self.velocities is None
                      else np.vstack([qdot, self.velocities]))
        return Trajectory(self.joint_names, np.concatenate([[0.0], self.times]),
                          np.vstack([q, self.positions]), velocities)

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(positions, velocities) at time t; before the first point its positions, after the
        last the last positions at rest."""
        times, pos = self.times, self.positions
        if t <= times[0]:
            return pos[0].copy(), np.zeros(pos.shape[1])
        if t >= times[-1]:
            return pos[-1].copy(), np.zeros(pos.shape[1])
        i = int(np.searchsorted(times, t, side='right')) - 1
        h = times[i + 1] - times[i]
        s = (t - times[i]) / h
        if self.velocities is None:
            slope = (pos[i + 1] - pos[i]) / h
            return pos[i] + slope * (t - times[i]), slope
        v0, v1 = self.velocities[i] * h, self.velocities[i + 1] * h
        p0, p1 = pos[i], pos[i + 1]
        h00, h10, h01, h11 = (2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s,
                              -2 * s**3 + 3 * s**2, s**3 - s**2)
        d00, d10, d01, d11 = 6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s
        return (h00 * p0 + h10 * v0 + h01 * p1 + h11 * v1,
                (d00 * p0 + d10 * v0 + d01 * p1 + d11 * v1) / h)


def parse_trajectory(joint_names, points, expected_names) -> Trajectory:
    """A Trajectory from a goal's joint names and points [(time s, positions, velocities)], in
    the order of `expected_names`; TrajectoryError with the reason if it is malformed."""
    names, expected = list(joint_names), list(expected_names)
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise TrajectoryError(INVALID_JOINTS, f'duplicate joint names {duplicates}')
    unknown = [n for n in names if n not in expected]
    missing = [n for n in expected if n not in names]
    if unknown or missing:
        raise TrajectoryError(INVALID_JOINTS, f'joint names {names} do not match the arm\'s '
                                              f'{expected} (unknown {unknown}, missing {missing})')
    if not points:
        raise TrajectoryError(INVALID_GOAL, 'the trajectory has no points')
    order = [names.index(n) for n in expected]
    times, positions, velocities = [], [], []
    for k, (t, q, qdot) in enumerate(points):
        if len(q) != len(names):
            raise TrajectoryError(INVALID_GOAL, f'point {k} has {len(q)} positions for '
                                                f'{len(names)} joints')
        if len(qdot) not in (0, len(names)):
            raise TrajectoryError(INVALID_GOAL, f'point {k} has {len(qdot)} velocities for '
                                                f'{len(names)} joints')
        values = [t, *q, *qdot]
        if not all(math.isfinite(v) for v in values):
            raise TrajectoryError(INVALID_GOAL, f'point {k} holds a NaN or infinite value')
        if t < 0.0 or (times and t <= times[-1]):
            raise TrajectoryError(INVALID_GOAL, f'time_from_start must increase from point to '
                                                f'point and not be negative (point {k}: {t:.3f} s)')
        times.append(float(t))
        positions.append([float(q[j]) for j in order])
        velocities.append([float(qdot[j]) for j in order] if len(qdot) else None)
    if any(v is None for v in velocities) and not all(v is None for v in velocities):
        raise TrajectoryError(INVALID_GOAL, 'velocities are given for some points only')
    return Trajectory(tuple(expected), np.array(times), np.array(positions),
                      None if velocities[0] is None else np.array(velocities))


def check_start(trajectory: Trajectory, q_now: np.ndarray, lower: np.ndarray,
                upper: np.ndarray, tolerance: float = START_TOLERANCE) -> None:
    """TrajectoryError (INVALID_GOAL) for a position outside the joint limits or a first point
    more than `tolerance` rad from the joints now (the sim does not interpolate to a far one)."""
    names = trajectory.joint_names
    for k, q in enumerate(trajectory.positions):
        bad = np.nonzero((q < lower) | (q > upper))[0]
        if len(bad):
            j = bad[0]
            raise TrajectoryError(INVALID_GOAL, f'point {k}: {names[j]} at {q[j]:.3f} rad outside '
                                                f'its limits [{lower[j]:.3f}, {upper[j]:.3f}]')
    gap = np.abs(trajectory.positions[0] - q_now)
    j = int(np.argmax(gap))
    if gap[j] > tolerance:
        raise TrajectoryError(INVALID_GOAL, f'the first point is {gap[j]:.3f} rad from the current '
                                            f'{names[j]} (more than {tolerance} rad): start the '
                                            'trajectory at the current joints')


def start_delay(stamp_ns: int, now_ns: int) -> float:
    """Seconds to wait before a trajectory stamped `stamp_ns` starts (0 for a zero stamp: start
    on receipt); TrajectoryError for a stamp too old or too far ahead."""
    if stamp_ns == 0:
        return 0.0
    delay = (stamp_ns - now_ns) * 1e-9
    if delay < -OLD_STAMP_TOLERANCE:
        raise TrajectoryError(OLD_HEADER_TIMESTAMP, f'header stamp {-delay:.2f} s in the past '
                                                    f'(more than {OLD_STAMP_TOLERANCE} s)')
    if delay > MAX_START_DELAY:
        raise TrajectoryError(INVALID_GOAL, f'header stamp {delay:.1f} s in the future (more '
                                            f'than {MAX_START_DELAY} s)')
    return max(0.0, delay)


@dataclasses.dataclass(frozen=True)
class Tolerances:
    """Per joint (arm order) position bounds in rad (inf = none) and the goal time (s)."""

    path: np.ndarray
    goal: np.ndarray
    goal_time: float = GOAL_TIME_TOLERANCE

    @classmethod
    def from_goal(cls, joint_names, path: dict | None = None, goal: dict | None = None,
                  goal_time: float = 0.0) -> Tolerances:
        """From a goal's {joint name: position tolerance}: 0 or absent takes the default, -1 (any
        negative value) means no bound; goal_time 0 takes GOAL_TIME_TOLERANCE."""
        def bounds(given, default):
            given = given or {}
            unknown = sorted(set(given) - set(joint_names))
            if unknown:
                raise TrajectoryError(INVALID_JOINTS, f'tolerance for unknown joints {unknown}')
            values = []
            for name in joint_names:
                v = float(given.get(name, 0.0))
                if not math.isfinite(v):
                    raise TrajectoryError(INVALID_GOAL, f'tolerance of {name} is not finite')
                values.append(default if v == 0.0 else math.inf if v < 0.0 else v)
            return np.array(values)
        if not math.isfinite(goal_time) or goal_time < 0.0:
            raise TrajectoryError(INVALID_GOAL, f'goal_time_tolerance {goal_time} s is invalid')
        return cls(bounds(path, PATH_TOLERANCE), bounds(goal, GOAL_TOLERANCE),
                   goal_time or GOAL_TIME_TOLERANCE)


class TrajectoryFollower:
    """Follows `trajectory` (from `parse_trajectory`) with `world`'s arm, one step at a time.

    scaled: whether trajectory time follows the speed scaling (see the module docstring).
    delay: seconds of trajectory time to hold the start before the trajectory begins.
    After each step `time` is the controller's trajectory time and `desired`, `actual`, `error`
    are (positions, velocities) pairs of the arm's joints, for feedback.
    """

    def __init__(self, world, trajectory: Trajectory, tolerances: Tolerances | None = None,
                 scaled: bool = True, delay: float = 0.0):
        _, q, qdot = world.joint_state()
        self.world = world
        self.trajectory = trajectory.from_state(q, qdot)
        self.tolerances = tolerances or Tolerances.from_goal(trajectory.joint_names)
        self.scaled = scaled
        self.time = self._robot_time = -float(delay)
        self.steps = 0
        zero = np.zeros(len(q))
        self.desired = self.trajectory.sample(self.time)
        self.actual = (q, qdot)
        self.error = (self.desired[0] - q, zero)

    def step(self, scaling: float = 100.0) -> Outcome | None:
        """One physics step at `scaling` percent; the Outcome once the trajectory has ended."""
        rate = min(max(float(scaling), 0.0), 100.0) / 100.0
        self._robot_time += TIME_STEP * rate
        self.time += TIME_STEP * (rate if self.scaled else 1.0)
        target, velocity = self.trajectory.sample(self._robot_time)
        self.world.step_arm(target, velocity * rate)
        self.steps += 1
        _, q, qdot = self.world.joint_state()
        self.desired = ((target, velocity) if self.time == self._robot_time
                        else self.trajectory.sample(self.time))
        self.actual = (q, qdot)
        self.error = (self.desired[0] - q, self.desired[1] - qdot)
        fault = self._contact_fault()
        if fault:
            return Outcome(PATH_TOLERANCE_VIOLATED, fault)
        names, off = self.trajectory.joint_names, np.abs(self.error[0])
        end = self.trajectory.duration
        if self.time < end:
            over = np.nonzero(off > self.tolerances.path)[0]
            if len(over):
                j = over[0]
                return Outcome(PATH_TOLERANCE_VIOLATED,
                               f'{names[j]} {off[j]:.3f} rad off its path (tolerance '
                               f'{self.tolerances.path[j]:.3f}) at {self.time:.2f} s')
            return None
        if np.all(off <= self.tolerances.goal):
            return Outcome(SUCCESSFUL)
        if self.time > end + self.tolerances.goal_time:
            j = int(np.argmax(off - self.tolerances.goal))
            return Outcome(GOAL_TOLERANCE_VIOLATED,
                           f'{names[j]} {off[j]:.3f} rad from its goal (tolerance '
                           f'{self.tolerances.goal[j]:.3f}) {self.tolerances.goal_time:.2f} s '
                           'after the last point')
        return None

    def _contact_fault(self) -> str:
        table_force, object_force, tip_z = self.world.arm_contacts()
        if tip_z < -TIP_DEPTH_LIMIT:
            return (f'the pusher tip is {-tip_z * 1e3:.1f} mm below the table top (limit '
                    f'{TIP_DEPTH_LIMIT * 1e3:.0f} mm)')
        if table_force > TABLE_FORCE_LIMIT:
            return f'the arm presses on the table with {table_force:.0f} N (limit {TABLE_FORCE_LIMIT:.0f} N)'
        if object_force > OBJECT_FORCE_LIMIT:
            return (f'the arm presses on the object with {object_force:.0f} N (limit '
                    f'{OBJECT_FORCE_LIMIT:.0f} N)')
        return ''

    def hold(self, outcome: Outcome | None = None) -> None:
        """Hold the arm: at the last point after a success, else where it is now."""
        last = self.trajectory.positions[-1] if outcome is not None and outcome.ok else None
        self.world.hold_arm(last)

    def run(self, scaling=lambda: 100.0, interrupt=lambda: None, real_time: bool = False,
            lock=None, on_progress=None, progress_period: float = 0.05) -> Outcome:
        """Step until the trajectory ends or interrupt() returns an Outcome (then the arm holds).

        scaling(): the speed scaling now (percent). lock: held around every step (and released
        between steps, so that others waiting for the world get it). real_time: pace the steps
        to wall time; paused (scaling 0) steps are paced too, so that a pause does not spin.
        on_progress(follower) is called about every `progress_period` s of wall time.
        """
        lock = lock if lock is not None else contextlib.nullcontext()
        deadline = last_progress = last_yield = time.monotonic()
        while True:
            with lock:
                outcome = interrupt()
                percent = scaling()
                if outcome is None:
                    outcome = self.step(percent)
                if outcome is not None:
                    self.hold(outcome)
                    return outcome
            now = time.monotonic()
            if on_progress is not None and now - last_progress >= progress_period:
                last_progress = now
                on_progress(self)
            if real_time or percent <= 0.0:
                deadline += TIME_STEP
                time.sleep(max(0.0, deadline - time.monotonic()))
            else:
                deadline = now
                if now - last_yield >= YIELD_PERIOD:
                    last_yield = now
                    time.sleep(0)     # let a thread waiting for the lock take it
