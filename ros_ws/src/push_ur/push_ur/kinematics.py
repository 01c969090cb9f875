"""Kinematics of Universal Robots arms from their standard DH parameters (ROS-free).

Frames: `base` is the frame the robot controller's own coordinates use (the URDF's `base` link:
`base_link` turned by pi about z); `tool0` is the flange. The chain base -> tool0 is the standard
DH chain of UR's published nominal parameters (`DH_PARAMS`, metres): joint i turns theta_i about
z, moves d_i along z and a_i along x, and turns alpha_i about x, with alpha = (pi/2, 0, 0, pi/2,
-pi/2, 0). A factory-calibrated robot differs by a few millimetres (its `kinematics_params`).

The inverse is closed form (8 solutions at most), derived from the chain:
- shoulder_pan q1: the wrist centre p5 = p6 - d6 z6 lies d4 off the plane through the base z axis
  that contains the arm, so p5 . (sin q1, -cos q1, 0) = d4 (two solutions, none when p5 is
  closer than d4 to the base z axis);
- wrist_2 q5: z1 . (p6 - o1) = d4 + d6 cos q5 (two solutions: the wrist flips);
- wrist_3 q6: z1 in tool0 coordinates is (sin q5 cos q6, -sin q5 sin q6, cos q5);
- shoulder_lift, elbow, wrist_1: frame 4 in frame 1 is a planar 3R arm with links a2, a3 (two
  elbow solutions) and q2 + q3 + q4 the angle of frame 4's x axis.

API (angles in rad, lengths in m, poses 4x4 homogeneous in `base`):
- `UrKinematics(ur_type='ur10', tool=None, lower=None, upper=None)`: `tool` is the 4x4 pose of
  the tip in tool0 (identity when None); `lower`/`upper` the joint limits (default +-2 pi, the
  elbow +-pi).
- `fk(q)`, `fk_tip(q)`: tool0 / tip pose for q (6,) -> (4, 4), or q (m, 6) -> (m, 4, 4).
- `ik(T, tip=False)` -> (n, 6), n <= 8: every solution for the pose of tool0 (of the tip when
  `tip`), each joint the representative modulo 2 pi nearest the middle of its limits; a solution
  with a joint that has no representative within its limits is dropped (nearest the middle first).
- `ik_nearest(T, q_ref, tip=False)` -> (6,) or None: among the solutions and all their 2 pi
  shifted copies within the limits, the one nearest `q_ref` in Euclidean (L2) joint distance.
- `ik_sorted(T, q_ref, tip=False)` -> (n, 6): those copies of every solution, nearest first.
- `ik_batch(Ts, tip=False)` -> (solutions (m, 8, 6) each joint in [-pi, pi), valid (m, 8)): no
  limits applied.
- `ik_path(Ts, q_start, tip=False)` -> (Q (m, 6), n_ok): a joint path through the poses, each the
  solution nearest the previous point (the first nearest `q_start`) and unwrapped to move
  continuously (no limits applied); rows from `n_ok` on (the first pose without a solution) are NaN.
- `frames(q)` -> (..., 7, 4, 4): the DH frames 0 (base) to 6 (tool0); the origins of 2 and 3 are
  the elbow and wrist_1 axes, of 4 and 5 the wrist_2 and wrist_3 axes.
- `branch(q)` -> (..., 3) of +-1: (shoulder, elbow, wrist) = signs of (the wrist centre's
  coordinate along frame 1's x axis, sin q3, sin q5). A straight move that keeps its branch never
  passes a singularity; a change means it crossed one.
- `singularity(q)` -> (..., 3): (wrist |sin q5|, shoulder: the wrist centre's distance (m) from
  the vertical plane through the base z axis parallel to the shoulder_lift axis, i.e.
  sqrt(r^2 - d4^2) for its horizontal distance r from the base z axis, elbow |sin q3|); each is 0
  at its singularity.
- `warm()`: compiles the numba kernels, or loads them from numba's cache (the first run on a
  machine takes 5 to 15 s on a busy 2 cores, later ones about 1 s), so that a node's first
  request is not slow.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

JOINT_NAMES = ('shoulder_pan_joint', 'shoulder_lift_joint', 'elbow_joint',
               'wrist_1_joint', 'wrist_2_joint', 'wrist_3_joint')


@dataclass(frozen=True)
class DhParams:
    """The six non-zero standard DH lengths of a UR arm (a1 = a4 = a5 = a6 = d2 = d3 = 0)."""
    d1: float
    a2: float
    a3: float
    d4: float
    d5: float
    d6: float

    def array(self) -> np.ndarray:
        return np.array([self.d1, self.a2, self.a3, self.d4, self.d5, self.d6])


# Universal Robots' published nominal values ("DH parameters for calculations of kinematics and
# dynamics"); the ur16e, ur30 and the newer models are left out until checked.
DH_PARAMS = {
    'ur3': DhParams(0.1519, -0.24365, -0.21325, 0.11235, 0.08535, 0.0819),
    'ur5': DhParams(0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823),
    'ur10': DhParams(0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922),
    'ur3e': DhParams(0.15185, -0.24355, -0.2132, 0.13105, 0.08535, 0.0921),
    'ur5e': DhParams(0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996),
    'ur10e': DhParams(0.1807, -0.6127, -0.57155, 0.17415, 0.11985, 0.11655),
    'ur20': DhParams(0.2363, -0.862, -0.7287, 0.201, 0.1593, 0.1543),
}

DEFAULT_LOWER = (-2 * math.pi, -2 * math.pi, -math.pi, -2 * math.pi, -2 * math.pi, -2 * math.pi)
DEFAULT_UPPER = (2 * math.pi, 2 * math.pi, math.pi, 2 * math.pi, 2 * math.pi, 2 * math.pi)

_TWO_PI = 2.0 * math.pi
_TOL = 1e-9          # relative slack of the acos/asin arguments at the workspace's edges
# cos and sin of alpha_i
_CA = np.array([0.0, 1.0, 1.0, 0.0, 0.0, 1.0])
_SA = np.array([1.0, 0.0, 0.0, 1.0, -1.0, 0.0])


@njit(cache=True)
def _wrap(x):
    """x moved by a multiple of 2 pi into [-pi, pi)."""
    return x - _TWO_PI * math.floor((x + math.pi) / _TWO_PI)


@njit(cache=True)
def _link(dh, i, theta, out):
    """DH transform of joint i (0-based) at angle theta, into out (4, 4)."""
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = _CA[i], _SA[i]
    a = dh[1] if i == 1 else (dh[2] if i == 2 else 0.0)
    d = dh[0] if i == 0 else (dh[i] if i >= 3 else 0.0)
    out[0, 0], out[0, 1], out[0, 2], out[0, 3] = ct, -st * ca, st * sa, a * ct
    out[1, 0], out[1, 1], out[1, 2], out[1, 3] = st, ct * ca, -ct * sa, a * st
    out[2, 0], out[2, 1], out[2, 2], out[2, 3] = 0.0, sa, ca, d
    out[3, 0], out[3, 1], out[3, 2], out[3, 3] = 0.0, 0.0, 0.0, 1.0


@njit(cache=True)
def _mul(A, B, out):
    for r in range(4):
        for c in range(4):
            out[r, c] = A[r, 0] * B[0, c] + A[r, 1] * B[1, c] + A[r, 2] * B[2, c] + A[r, 3] * B[3, c]


@njit(cache=True)
def _rigid_inv(A, out):
    for r in range(3):
        for c in range(3):
            out[r, c] = A[c, r]
        out[r, 3] = -(A[0, r] * A[0, 3] + A[1, r] * A[1, 3] + A[2, r] * A[2, 3])
        out[3, r] = 0.0
    out[3, 3] = 1.0


@njit(cache=True)
def _frames_into(dh, q, out):
    """DH frames 0..6 of q (6,) into out (7, 4, 4)."""
    link = np.empty((4, 4))
    out[0] = 0.0
    for r in range(4):
        out[0, r, r] = 1.0      # (np.eye takes seconds to compile)
    for i in range(6):
        _link(dh, i, q[i], link)
        _mul(out[i], link, out[i + 1])


@njit(cache=True)
def _frames_batch(dh, Q, out):
    for k in range(Q.shape[0]):
        _frames_into(dh, Q[k], out[k])


@njit(cache=True)
def _fk_batch(dh, Q, tool, out):
    """tool0 @ tool for each row of Q (m, 6) into out (m, 4, 4)."""
    frames = np.empty((7, 4, 4))
    for k in range(Q.shape[0]):
        _frames_into(dh, Q[k], frames)
        _mul(frames[6], tool, out[k])


@njit(cache=True)
def _ik_into(dh, T, q6_default, sols, valid, work):
    """All (at most 8) solutions for the tool0 pose T, each joint in [-pi, pi), into sols (8, 6);
    valid (8,) marks the ones that exist. q6_default is wrist_3 where the wrist is singular;
    work is scratch space (6, 4, 4)."""
    d1, a2, a3, d4, d5, d6 = dh[0], dh[1], dh[2], dh[3], dh[4], dh[5]
    for k in range(8):
        valid[k] = False
    px, py = T[0, 3], T[1, 3]
    p5x, p5y = px - d6 * T[0, 2], py - d6 * T[1, 2]
    r = math.sqrt(p5x * p5x + p5y * p5y)
    if r * (1.0 + _TOL) < d4:
        return
    phi = math.atan2(p5y, p5x)
    off = math.asin(min(1.0, d4 / r))
    a1, a5, a6, tmp, inv, t14 = work[0], work[1], work[2], work[3], work[4], work[5]
    for i1 in range(2):
        q1 = phi + off if i1 == 0 else phi + math.pi - off
        s1, c1 = math.sin(q1), math.cos(q1)
        c5 = (s1 * px - c1 * py - d4) / d6
        if abs(c5) > 1.0 + _TOL:
            continue
        c5 = max(-1.0, min(1.0, c5))
        _link(dh, 0, q1, a1)
        for i5 in range(2):
            q5 = math.acos(c5) if i5 == 0 else -math.acos(c5)
            s5 = math.sin(q5)
            if abs(s5) < 1e-12:
                q6 = q6_default
            else:
                q6 = math.atan2(-(s1 * T[0, 1] - c1 * T[1, 1]) / s5,
                                (s1 * T[0, 0] - c1 * T[1, 0]) / s5)
            # frame 4 in frame 1: A1^-1 T (A5 A6)^-1
            _link(dh, 4, q5, a5)
            _link(dh, 5, q6, a6)
            _mul(a5, a6, tmp)
            _rigid_inv(tmp, inv)
            _mul(T, inv, tmp)
            _rigid_inv(a1, inv)
            _mul(inv, tmp, t14)
            x, y = t14[0, 3], t14[1, 3]
            c3 = (x * x + y * y - a2 * a2 - a3 * a3) / (2.0 * a2 * a3)
            if abs(c3) > 1.0 + _TOL:
                continue
            c3 = max(-1.0, min(1.0, c3))
            q234 = math.atan2(t14[1, 0], t14[0, 0])
            for i3 in range(2):
                q3 = math.acos(c3) if i3 == 0 else -math.acos(c3)
                q2 = math.atan2(y, x) - math.atan2(a3 * math.sin(q3), a2 + a3 * c3)
                k = 4 * i1 + 2 * i5 + i3
                sols[k, 0] = _wrap(q1)
                sols[k, 1] = _wrap(q2)
                sols[k, 2] = _wrap(q3)
                sols[k, 3] = _wrap(q234 - q2 - q3)
                sols[k, 4] = _wrap(q5)
                sols[k, 5] = _wrap(q6)
                valid[k] = True


@njit(cache=True)
def _ik_batch(dh, Ts, q6_default, sols, valid):
    work = np.empty((6, 4, 4))
    for m in range(Ts.shape[0]):
        _ik_into(dh, Ts[m], q6_default, sols[m], valid[m], work)


@njit(cache=True)
def _ik_sorted(dh, T, q_ref, lower, upper):
    """Every solution for T with each joint the copy (mod 2 pi) within its limits nearest q_ref,
    sorted by L2 distance from q_ref: (n, 6); solutions with a joint that has none are dropped."""
    sols = np.empty((8, 6))
    valid = np.empty(8, np.bool_)
    _ik_into(dh, T, q_ref[5], sols, valid, np.empty((6, 4, 4)))
    near = np.empty((8, 6))
    dist = np.empty(8)
    cand = np.empty(6)
    n = 0
    for k in range(8):
        if not valid[k]:
            continue
        total = 0.0
        for j in range(6):
            base = q_ref[j] + _wrap(sols[k, j] - q_ref[j])
            pick, pick_d = 0.0, np.inf
            for shift in (0.0, -_TWO_PI, _TWO_PI):
                v = base + shift
                if v >= lower[j] and v <= upper[j] and abs(v - q_ref[j]) < pick_d:
                    pick, pick_d = v, abs(v - q_ref[j])
            cand[j] = pick
            total += pick_d * pick_d
        if total == np.inf:
            continue
        i = n                   # insertion sort (np.argsort takes seconds to compile)
        while i > 0 and dist[i - 1] > total:
            dist[i] = dist[i - 1]
            near[i] = near[i - 1]
            i -= 1
        dist[i] = total
        near[i] = cand
        n += 1
    return near[:n]


@njit(cache=True)
def _follow(sols, valid, q_start):
    """Joint path through precomputed solutions (m, 8, 6): each point the solution nearest the
    previous one, unwrapped to it; returns (Q (m, 6), index of the first point without a
    solution or m)."""
    m = sols.shape[0]
    Q = np.full((m, 6), np.nan)
    prev = q_start.copy()
    for i in range(m):
        best_d, best_k = np.inf, -1
        for k in range(8):
            if not valid[i, k]:
                continue
            dist = 0.0
            for j in range(6):
                e = _wrap(sols[i, k, j] - prev[j])
                dist += e * e
            if dist < best_d:
                best_d, best_k = dist, k
        if best_k < 0:
            return Q, i
        for j in range(6):
            prev[j] += _wrap(sols[i, best_k, j] - prev[j])
        Q[i] = prev
    return Q, m


def _poses(T) -> tuple[np.ndarray, bool]:
    T = np.ascontiguousarray(T, dtype=float)
    single = T.ndim == 2
    return (T[None] if single else T.reshape(-1, 4, 4)), single


def _joints(q) -> tuple[np.ndarray, bool]:
    q = np.ascontiguousarray(q, dtype=float)
    single = q.ndim == 1
    return (q[None] if single else q.reshape(-1, 6)), single


class UrKinematics:
    """Forward and inverse kinematics of one UR model with a tool (see the module docstring)."""

    def __init__(self, ur_type: str | DhParams = 'ur10', tool=None, lower=None, upper=None):
        if isinstance(ur_type, DhParams):
            self.dh = ur_type
        elif ur_type in DH_PARAMS:
            self.dh = DH_PARAMS[ur_type]
        else:
            raise ValueError(f'unknown ur_type {ur_type!r}: known are {sorted(DH_PARAMS)}')
        self._dh = self.dh.array()
        self.tool = np.eye(4) if tool is None else np.array(tool, dtype=float).reshape(4, 4)
        self._tool_inv = np.linalg.inv(self.tool)
        self.lower = np.array(DEFAULT_LOWER if lower is None else lower, dtype=float)
        self.upper = np.array(DEFAULT_UPPER if upper is None else upper, dtype=float)
        if self.lower.shape != (6,) or self.upper.shape != (6,) or np.any(self.lower >= self.upper):
            raise ValueError(f'joint limits need 6 lower < upper values, got {self.lower}, {self.upper}')
        self._middle = 0.5 * (self.lower + self.upper)

    # forward
    def frames(self, q) -> np.ndarray:
        """DH frames 0..6 in base: q (6,) -> (7, 4, 4), q (m, 6) -> (m, 7, 4, 4)."""
        Q, single = _joints(q)
        out = np.empty((Q.shape[0], 7, 4, 4))
        _frames_batch(self._dh, Q, out)
        return out[0] if single else out

    def fk(self, q) -> np.ndarray:
        """Pose of tool0 in base: q (6,) -> (4, 4), q (m, 6) -> (m, 4, 4)."""
        return self._fk(q, np.eye(4))

    def fk_tip(self, q) -> np.ndarray:
        """Pose of the tool's tip (tool0 @ tool) in base."""
        return self._fk(q, self.tool)

    def _fk(self, q, tool) -> np.ndarray:
        Q, single = _joints(q)
        out = np.empty((Q.shape[0], 4, 4))
        _fk_batch(self._dh, Q, tool, out)
        return out[0] if single else out

    # inverse
    def _tool0(self, T, tip: bool) -> np.ndarray:
        T = np.asarray(T, dtype=float)
        return np.ascontiguousarray(T @ self._tool_inv if tip else T)

    def ik(self, T, tip: bool = False) -> np.ndarray:
        """Every solution within the limits for one pose (4, 4): (n, 6), n <= 8, each joint the
        copy nearest the middle of its range."""
        return self.ik_sorted(T, self._middle, tip)

    def ik_sorted(self, T, q_ref, tip: bool = False) -> np.ndarray:
        """Every solution with each joint the copy within its limits nearest q_ref, nearest
        first (L2): (n, 6), n <= 8."""
        return _ik_sorted(self._dh, self._tool0(T, tip), np.asarray(q_ref, dtype=float),
                          self.lower, self.upper)

    def ik_nearest(self, T, q_ref, tip: bool = False) -> np.ndarray | None:
        """The solution (or 2 pi shifted copy) within the limits nearest q_ref (L2), or None."""
        sols = self.ik_sorted(T, q_ref, tip)
        return sols[0] if len(sols) else None

    def ik_batch(self, Ts, tip: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Raw solutions of many poses (m, 4, 4): ((m, 8, 6) in [-pi, pi), valid (m, 8))."""
        Ts, _ = _poses(self._tool0(Ts, tip))
        sols = np.zeros((Ts.shape[0], 8, 6))
        valid = np.zeros((Ts.shape[0], 8), bool)
        _ik_batch(self._dh, Ts, 0.0, sols, valid)
        return sols, valid

    def ik_path(self, Ts, q_start, tip: bool = False) -> tuple[np.ndarray, int]:
        """Continuous joint path through the poses (m, 4, 4): (Q (m, 6), n_ok)."""
        sols, valid = self.ik_batch(Ts, tip)
        Q, n_ok = _follow(sols, valid, np.asarray(q_start, dtype=float))
        return Q, int(n_ok)

    # branches and singularities
    def _shoulder_offset(self, Q: np.ndarray) -> np.ndarray:
        """The wrist centre's coordinate along frame 1's x axis: a2 c2 + a3 c23 + d5 s234."""
        dh = self.dh
        return (dh.a2 * np.cos(Q[..., 1]) + dh.a3 * np.cos(Q[..., 1] + Q[..., 2])
                + dh.d5 * np.sin(Q[..., 1] + Q[..., 2] + Q[..., 3]))

    def branch(self, q) -> np.ndarray:
        """(..., 3) signs (+1/-1) of (shoulder, elbow, wrist); see the module docstring."""
        Q = np.asarray(q, dtype=float)
        signs = np.stack([self._shoulder_offset(Q), np.sin(Q[..., 2]), np.sin(Q[..., 4])], axis=-1)
        return np.where(signs >= 0, 1, -1)

    def singularity(self, q) -> np.ndarray:
        """(..., 3): (|sin q5|, shoulder distance in m, |sin q3|); 0 at each singularity."""
        Q = np.asarray(q, dtype=float)
        return np.stack([np.abs(np.sin(Q[..., 4])), np.abs(self._shoulder_offset(Q)),
                         np.abs(np.sin(Q[..., 2]))], axis=-1)

    def within_limits(self, q) -> np.ndarray:
        """Whether every joint of q (..., 6) lies within its limits: (...,) bool."""
        Q = np.asarray(q, dtype=float)
        return np.all((Q >= self.lower) & (Q <= self.upper), axis=-1)


def warm() -> None:
    """Compiles every kernel on a tiny case."""
    kin = UrKinematics('ur10')
    q = np.array([0.1, -1.2, 1.3, -1.6, -1.5, 0.2])
    T = kin.fk(q)
    kin.frames(q)
    kin.ik(T)
    kin.ik_nearest(T, q)
    kin.ik_batch(T[None])
    kin.ik_path(T[None], q)
