"""The joint trajectory of one push with a UR arm (ROS-free).

`plan_push` turns a straight push segment on the table into joint trajectory points, or raises
`MotionError` with the reason before anything moves. The motion, leg by leg (names of
`PushMotion.legs`):
- `approach`: joint-space move from the current joints q0 to the pusher tip above the start,
  at height push_height + max(min_above, object_height + clearance);
- `descend`: straight down to push_height;
- `push`: the straight segment at the commanded tip speed (after a short ramp);
- `settle`: the end point held for settle_time;
- `lift`: straight up to the height above the end;
- `retreat`: joint-space move to the parked pose.
The pusher points straight down (tool0's z axis along -z of `table`, its x axis along +x).
The straight legs are sampled every `ik_spacing` metres through IK, each point the solution
nearest the previous one; the first is the solution above the start nearest q0 (the others are
tried in turn when it fails a check). Every leg starts and ends at rest; consecutive legs share
their boundary point. Straight legs are timed along the tip's path with the joint velocity and
acceleration limits (times `safety`), joint-space legs by a trapezoid in joint space with
`free_velocity` and `max_acceleration`.

Rejections (`MotionError.reason` names the point, x y z in `table`, and what failed): a point
without an IK solution, a joint leaving its limits, a change of solution branch along a straight
leg, a joint jump between samples, a point within a singularity margin, an elbow or wrist axis
below `min_link_height`, a tip further than `max_deviation` off the line between samples, a
push slower than commanded because of the joint limits, and a joint-space move that brings the
tip too low (below object_height + free_clearance over the workspace, below min_link_height
elsewhere).

API:
- `plan_push(kin, q0, start, end, speed, object_height, base_in_table=SIM_BASE_IN_TABLE,
  limits=MotionLimits()) -> PushMotion`; `kin` is a `UrKinematics` whose tool is the pusher tip
  (`pusher_kinematics()` for the sim's arm); start and end are (x, y) in `table`, speed in m/s,
  object_height in m, base_in_table the 4x4 pose of the controller's `base` frame in `table`.
- `PushMotion`: `joint_names` (without prefix), `positions` (N, 6), `velocities` (N, 6),
  `times` (N,) from 0, `tip_path` (N, 3) in `table`, `legs` {name: (first, last)} inclusive
  point indices, `duration`.
- `MotionError(reason)`: a ValueError; `str(error)` and `error.reason` are the reason.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from push_ur.kinematics import JOINT_NAMES, UrKinematics

PUSHER_LENGTH = 0.20                         # tool0 to the pusher's lower end along tool0 z (m)
PARKED = (0.0, -2.3, 1.4, -0.671, -1.5708, 0.0)   # out of the camera's view (the sim's HOME)
UR10_MAX_VELOCITY = (2.09, 2.09, 3.14, 3.14, 3.14, 3.14)   # rad/s
TIP_DOWN = np.diag([1.0, -1.0, -1.0])        # tip orientation in `table`: z down, x along +x
LEG_NAMES = ('approach', 'descend', 'push', 'settle', 'lift', 'retreat')
_CHECK_STEP = 0.01                           # rad: joint step of the joint-space legs' checks
_LINK_NAMES = ('elbow', 'wrist_1', 'wrist_2', 'wrist_3')   # the axes at DH frame origins 2..5
_BRANCH_NAMES = ('shoulder', 'elbow', 'wrist')


def _pose(rotation, translation) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = rotation
    T[:3, 3] = translation
    return T


def _rz(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


# The sim's controller `base`: base_link at (-0.70, 0, 0) in table, turned by pi about z.
SIM_BASE_IN_TABLE = _pose(_rz(math.pi), (-0.70, 0.0, 0.0))


def pusher_tool(length: float = PUSHER_LENGTH) -> np.ndarray:
    """Pose (4, 4) of the pusher tip in tool0: `length` along tool0's z axis."""
    return _pose(np.eye(3), (0.0, 0.0, length))


def pusher_kinematics(ur_type: str = 'ur10', length: float = PUSHER_LENGTH, lower=None,
                      upper=None) -> UrKinematics:
    """Kinematics of a UR arm whose tool is the pusher tip."""
    return UrKinematics(ur_type, tool=pusher_tool(length), lower=lower, upper=upper)


@dataclass(frozen=True)
class MotionLimits:
    """How one push moves; lengths in m, speeds in m/s, joint rates in rad/s and rad/s^2."""
    push_height: float = 0.005           # tip above the table during the push
    clearance: float = 0.06              # tip above the object's top when it moves above
    min_above: float = 0.12              # the tip above push_height at least, when above
    move_speed: float = 0.1              # tip speed of the descent and the lift
    tip_acceleration: float = 0.5        # tip acceleration on the straight legs
    free_velocity: tuple = (1.0,) * 6    # joint speeds of the joint-space legs
    max_velocity: tuple = UR10_MAX_VELOCITY
    max_acceleration: tuple = (2.0,) * 6
    safety: float = 0.9                  # straight legs are timed at this share of the limits
    ik_spacing: float = 0.002            # IK samples along the straight legs
    max_deviation: float = 0.001         # tip off the line between samples (joint-linear)
    max_joint_step: float = 0.1          # between consecutive samples of a straight leg
    wrist_margin: float = 0.1            # |sin wrist_2| at least
    shoulder_margin: float = 0.05        # wrist centre from the shoulder singularity (m)
    elbow_margin: float = 0.1            # |sin elbow| at least
    free_clearance: float = 0.03         # tip above the object's top in joint-space moves
    workspace: float = 0.40              # |x|, |y| in table where free_clearance applies
    min_link_height: float = 0.05        # elbow and wrist axes (and the tip in joint-space moves)
    settle_time: float = 0.25            # hold at the end of the push (s)
    sample_time: float = 0.04            # time between points of the joint-space legs (s)
    parked: tuple = PARKED


class MotionError(ValueError):
    """A push that cannot be planned; `reason` says where and why."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


@dataclass(frozen=True)
class PushMotion:
    """Joint trajectory points of one push (see the module docstring)."""
    joint_names: tuple
    positions: np.ndarray
    velocities: np.ndarray
    times: np.ndarray
    tip_path: np.ndarray
    legs: dict

    @property
    def duration(self) -> float:
        return float(self.times[-1])


def _xyz(p) -> str:
    return f'({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f})'


def _line_points(corners: list[np.ndarray], spacing: float) -> tuple[np.ndarray, list[int]]:
    """Points every <= spacing along the polyline through corners (at least 2 segments per
    leg) and the index of each corner."""
    points, index = [corners[0][None]], [0]
    for a, b in zip(corners[:-1], corners[1:]):
        n = max(2, math.ceil(np.linalg.norm(b - a) / spacing))
        points.append(a + (b - a) * (np.arange(1, n + 1) / n)[:, None])
        index.append(index[-1] + n)
    return np.concatenate(points), index


def _tip_poses(points: np.ndarray, base_in_table: np.ndarray) -> np.ndarray:
    """Tip poses (m, 4, 4) in base for tip positions in table, pointing down."""
    table_to_base = np.linalg.inv(base_in_table)
    T = np.broadcast_to(np.eye(4), (len(points), 4, 4)).copy()
    T[:, :3, :3] = table_to_base[:3, :3] @ TIP_DOWN
    T[:, :3, 3] = points @ table_to_base[:3, :3].T + table_to_base[:3, 3]
    return T


def _to_table(base_in_table: np.ndarray, p: np.ndarray) -> np.ndarray:
    return p @ base_in_table[:3, :3].T + base_in_table[:3, 3]


def _segment_distance(p, a, b) -> np.ndarray:
    """Distance of each p (m, 3) from the segment a-b (rows of a, b)."""
    d = b - a
    t = np.clip(np.einsum('ij,ij->i', p - a, d) / np.maximum(np.einsum('ij,ij->i', d, d), 1e-300),
                0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * d), axis=1)


def _first(flags: np.ndarray) -> int:
    """Index of the first True row, or the length when none."""
    hits = np.flatnonzero(flags)
    return int(hits[0]) if len(hits) else len(flags)


def _link_heights(kin: UrKinematics, Q: np.ndarray, base_in_table: np.ndarray) -> np.ndarray:
    """Table z of the elbow and wrist axes (DH frame origins 2..5): (m, 4)."""
    origins = kin.frames(Q)[:, 2:6, :3, 3]
    return origins @ base_in_table[2, :3] + base_in_table[2, 3]


def _check_line(kin, Q, n_ok, points, base_in_table, lim: MotionLimits) -> str | None:
    """The first failure along the straight legs' joint path Q, or None."""
    m = len(points)
    failures = [(n_ok, 0, lambda i: 'no IK solution: the pusher cannot reach it')]
    Qs = Q[:n_ok]
    out = ~((Qs >= kin.lower) & (Qs <= kin.upper))
    i = _first(out.any(axis=1))
    if i < n_ok:
        j = int(np.argmax(out[i]))
        failures.append((i, 1, lambda i, j=j: f'{JOINT_NAMES[j]} would leave its limits '
                         f'[{kin.lower[j]:.3f}, {kin.upper[j]:.3f}] rad ({Qs[i, j]:.3f})'))
    change = kin.branch(Qs) != kin.branch(Qs[0])
    i = _first(change.any(axis=1))
    if i < n_ok:
        b = int(np.argmax(change[i]))
        failures.append((i, 2, lambda i, b=b: f'the {_BRANCH_NAMES[b]} branch of the IK solution '
                         'changes (the line crosses a singularity)'))
    steps = np.abs(np.diff(Qs, axis=0))
    i = _first(steps.max(axis=1) > lim.max_joint_step) + 1
    if i < n_ok:
        j = int(np.argmax(steps[i - 1]))
        failures.append((i, 3, lambda i, j=j: f'{JOINT_NAMES[j]} jumps {steps[i - 1, j]:.3f} rad '
                         f'from the previous sample (> max_joint_step {lim.max_joint_step})'))
    sing = kin.singularity(Qs)
    margins = np.array([lim.wrist_margin, lim.shoulder_margin, lim.elbow_margin])
    near = sing < margins
    i = _first(near.any(axis=1))
    if i < n_ok:
        k = int(np.argmax(near[i]))
        what = ('wrist singularity margin: |sin wrist_2| = {:.3f} < {}',
                'shoulder singularity margin: the wrist centre is {:.3f} m from it (< {} m)',
                'elbow singularity margin (arm stretched or folded): |sin elbow| = {:.3f} < {}')[k]
        failures.append((i, 4, lambda i, k=k, what=what: 'within the '
                         + what.format(sing[i, k], margins[k])))
    heights = _link_heights(kin, Qs, base_in_table)
    low = heights < lim.min_link_height
    i = _first(low.any(axis=1))
    if i < n_ok:
        k = int(np.argmax(low[i]))
        failures.append((i, 5, lambda i, k=k: f'the {_LINK_NAMES[k]} axis would be at z = '
                         f'{heights[i, k]:.3f} m (< min_link_height {lim.min_link_height})'))
    if n_ok > 1:
        mid_tip = _to_table(base_in_table, kin.fk_tip(0.5 * (Qs[1:] + Qs[:-1]))[:, :3, 3])
        off = _segment_distance(mid_tip, points[:n_ok - 1], points[1:n_ok])
        i = _first(off > lim.max_deviation) + 1
        if i < n_ok:
            failures.append((i, 6, lambda i: f'the tip leaves the line by {off[i - 1] * 1e3:.3g} mm '
                             f'between samples (> max_deviation {lim.max_deviation * 1e3:.3g} mm)'))
    i, _, reason = min(failures, key=lambda f: f[:2])
    if i >= m:
        return None
    return f'at {_xyz(points[i])} in table: {reason(i)}'


def _time_line(Q, s, v_tip, lim: MotionLimits) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Times (n,) and velocities (n, 6) along a sampled straight leg (tip arc length s), at rest
    at both ends, and the joint-limited tip speed cap (n,)."""
    vmax = lim.safety * np.asarray(lim.max_velocity)
    amax = lim.safety * np.asarray(lim.max_acceleration)
    dq = np.gradient(Q, s, axis=0)
    ddq = np.gradient(dq, s, axis=0)
    with np.errstate(divide='ignore'):
        cap = np.minimum(np.min(vmax / np.abs(dq), axis=1),
                         np.min(np.sqrt(0.5 * amax / np.abs(ddq)), axis=1))
        sd_max = np.minimum(v_tip, cap)
        acc = np.min((amax - np.abs(ddq) * sd_max[:, None] ** 2) / np.abs(dq), axis=1)
    acc = np.minimum(acc, lim.tip_acceleration)
    ds = np.diff(s)
    sd = sd_max.copy()
    sd[0] = sd[-1] = 0.0
    seg_acc = np.minimum(acc[1:], acc[:-1])
    for k in range(len(ds)):
        sd[k + 1] = min(sd[k + 1], math.sqrt(sd[k] ** 2 + 2.0 * seg_acc[k] * ds[k]))
    for k in range(len(ds) - 1, -1, -1):
        sd[k] = min(sd[k], math.sqrt(sd[k + 1] ** 2 + 2.0 * seg_acc[k] * ds[k]))
    times = np.concatenate([[0.0], np.cumsum(2.0 * ds / (sd[1:] + sd[:-1]))])
    return times, dq * sd[:, None], cap


def _time_joint_move(qa, qb, lim: MotionLimits) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Positions (n, 6), velocities (n, 6) and times (n,) of a trapezoid in joint space from qa
    to qb with free_velocity and max_acceleration; one point when qa == qb."""
    D = qb - qa
    span = np.abs(D)
    if span.max() < 1e-12:
        return qa[None], np.zeros((1, 6)), np.zeros(1)
    moving = span > 1e-12
    v = float(np.min(np.asarray(lim.free_velocity)[moving] / span[moving]))
    a = float(np.min(np.asarray(lim.max_acceleration)[moving] / span[moving]))
    if v * v / a >= 1.0:          # triangle: never reaches v
        v = math.sqrt(a)
        t_acc, t_total = v / a, 2.0 * v / a
    else:
        t_acc = v / a
        t_total = 2.0 * t_acc + (1.0 - v * v / a) / v
    n = max(2, math.ceil(t_total / lim.sample_time))
    t = np.linspace(0.0, t_total, n + 1)
    t_dec = np.maximum(t_total - t, 0.0)
    s = np.where(t < t_acc, 0.5 * a * t * t,
                 np.where(t_dec < t_acc, 1.0 - 0.5 * a * t_dec * t_dec, v * (t - 0.5 * t_acc)))
    sd = np.minimum(np.minimum(a * t, a * t_dec), v)
    s[-1], sd[-1] = 1.0, 0.0
    return qa + s[:, None] * D, sd[:, None] * D, t


def _check_joint_move(kin, qa, qb, what, object_height, base_in_table, lim) -> None:
    """Raises MotionError when the joint-linear move qa -> qb brings the tip or a link too low."""
    n = max(2, math.ceil(np.abs(qb - qa).max() / _CHECK_STEP))
    Q = qa + np.linspace(0.0, 1.0, n + 1)[:, None] * (qb - qa)
    tip = _to_table(base_in_table, kin.fk_tip(Q)[:, :3, 3])
    over = np.all(np.abs(tip[:, :2]) <= lim.workspace, axis=1)
    floor = np.where(over, object_height + lim.free_clearance, lim.min_link_height)
    i = _first(tip[:, 2] < floor)
    if i < len(Q):
        raise MotionError(f'{what} brings the tip to {_xyz(tip[i])} in table (z below '
                          f'{floor[i]:.3f} m)')
    heights = _link_heights(kin, Q, base_in_table)
    low = heights < lim.min_link_height
    i = _first(low.any(axis=1))
    if i < len(Q):
        k = int(np.argmax(low[i]))
        raise MotionError(f'{what} brings the {_LINK_NAMES[k]} axis to z = {heights[i, k]:.3f} m '
                          f'(< min_link_height {lim.min_link_height}) with the tip at {_xyz(tip[i])}')


def _check_inputs(kin, q0, start, end, speed, object_height, lim) -> None:
    if q0.shape != (6,) or not np.all(np.isfinite(q0)):
        raise MotionError(f'the current joints must be 6 finite angles, got {q0.tolist()}')
    if not kin.within_limits(q0):
        raise MotionError(f'the current joints {np.round(q0, 3).tolist()} are outside the joint limits')
    if not kin.within_limits(np.asarray(lim.parked)):
        raise MotionError(f'the parked pose {list(lim.parked)} is outside the joint limits')
    if start.shape != (2,) or end.shape != (2,) or not np.all(np.isfinite([*start, *end])):
        raise MotionError(f'start and end must be finite (x, y), got {start.tolist()}, {end.tolist()}')
    if np.linalg.norm(end - start) < 1e-4:
        raise MotionError('zero-length push: start and end are less than 0.1 mm apart')
    if not (math.isfinite(speed) and speed > 0):
        raise MotionError(f'push speed {speed} m/s is not positive')
    if not (math.isfinite(object_height) and object_height >= 0):
        raise MotionError(f'object height {object_height} m is not a length')


def plan_push(kin: UrKinematics, q0, start, end, speed: float, object_height: float,
              base_in_table: np.ndarray = SIM_BASE_IN_TABLE,
              limits: MotionLimits = MotionLimits()) -> PushMotion:
    """The trajectory of one push from the joints q0 (see the module docstring); raises
    MotionError with the reason when it cannot be done."""
    lim = limits
    q0 = np.asarray(q0, dtype=float).reshape(-1)
    start, end = np.asarray(start, dtype=float).reshape(-1), np.asarray(end, dtype=float).reshape(-1)
    speed, object_height = float(speed), float(object_height)
    _check_inputs(kin, q0, start, end, speed, object_height, lim)
    base_in_table = np.asarray(base_in_table, dtype=float)
    z_above = lim.push_height + max(lim.min_above, object_height + lim.clearance)
    corners = [np.array([*start, z_above]), np.array([*start, lim.push_height]),
               np.array([*end, lim.push_height]), np.array([*end, z_above])]
    points, corner_index = _line_points(corners, lim.ik_spacing)
    poses = _tip_poses(points, base_in_table)

    candidates = kin.ik_sorted(poses[0], q0, tip=True)
    if len(candidates) == 0:
        reachable = kin.ik_batch(poses[0], tip=True)[1].any()
        raise MotionError(f'at {_xyz(points[0])} in table: ' + (
            'no IK solution within the joint limits' if reachable
            else 'no IK solution: the pusher cannot reach it'))
    first_reason = None
    for q_start in candidates:
        Q, n_ok = kin.ik_path(poses, q_start, tip=True)
        reason = _check_line(kin, Q, n_ok, points, base_in_table, lim)
        if reason is None:
            break
        first_reason = first_reason or reason
    else:
        raise MotionError(first_reason)

    parked = np.asarray(lim.parked, dtype=float)
    _check_joint_move(kin, q0, Q[0], 'the move to above the start', object_height, base_in_table, lim)
    _check_joint_move(kin, Q[-1], parked, 'the move to the parked pose', object_height,
                      base_in_table, lim)

    positions, velocities, times, legs = [], [], [], {}

    def append(name, P, V, T):
        """Adds a leg that starts where the previous one ended (the shared point kept once)."""
        count = sum(len(p) for p in positions)
        skip = 1 if count else 0
        t0 = times[-1][-1] if count else 0.0
        positions.append(P[skip:])
        velocities.append(V[skip:])
        times.append(T[skip:] + t0)
        legs[name] = (count - skip, count - skip + len(P) - 1)

    append('approach', *_time_joint_move(q0, Q[0], lim))
    for name, (a, b), v in zip(('descend', 'push', 'lift'),
                               ((corner_index[0], corner_index[1]), (corner_index[1], corner_index[2]),
                                (corner_index[2], corner_index[3])),
                               (lim.move_speed, speed, lim.move_speed)):
        Qs = Q[a:b + 1]
        s = np.linalg.norm(points[a:b + 1] - points[a], axis=1)
        T, V, cap = _time_line(Qs, s, v, lim)
        if name == 'push' and np.any(cap < speed):
            i = int(np.argmin(cap))
            raise MotionError(f'at {_xyz(points[a + i])} in table: the joint limits cap the push '
                              f'speed at {cap[i]:.3f} m/s (< {speed:.3f} m/s commanded)')
        append(name, Qs, V, T)
        if name == 'push':
            append('settle', np.repeat(Qs[-1:], 2, axis=0), np.zeros((2, 6)),
                   np.array([0.0, lim.settle_time]))
    append('retreat', *_time_joint_move(Q[-1], parked, lim))

    P = np.concatenate(positions)
    tip = _to_table(base_in_table, kin.fk_tip(P)[:, :3, 3])
    return PushMotion(joint_names=JOINT_NAMES, positions=P, velocities=np.concatenate(velocities),
                      times=np.concatenate(times), tip_path=tip, legs=legs)
