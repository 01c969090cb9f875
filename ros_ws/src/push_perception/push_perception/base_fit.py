"""The robot's `base` frame in `table` from points touched with the pusher tip (ROS-free).

Each point is known twice: in `base` (the tip by forward kinematics of the joint states) and in
`table` (a board corner, say). `fit_rigid` is the least-squares rigid transform (Kabsch /
Umeyama without scale, a proper rotation); `fit_planar` keeps base z = table z and fits x, y, z
and the yaw only, for a robot known to stand level on the table.

The touched-points file (`calibrate --base-points`), at least 3 non-collinear points:
```yaml
points:
  - base: [x, y, z]      # the pusher tip in the robot's base frame (m), forward kinematics
    table: [x, y, z]     # the same point in table (m)
  - base: [x, y, z]
    corner: 12           # or: the board's chessboard corner with this id (at table z = 0)
```
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import yaml


@dataclasses.dataclass(frozen=True)
class BaseFit:
    """T_table_base (4x4: p_table = R p_base + t) and the residuals of the points (m)."""

    T_table_base: np.ndarray
    residuals: np.ndarray       # (N,) distances between the mapped base points and the table points
    method: str                 # 'rigid' or 'planar'

    @property
    def rms(self) -> float:
        return float(np.sqrt(np.mean(self.residuals ** 2)))

    @property
    def max(self) -> float:
        return float(np.max(self.residuals))


def _pairs(base_points, table_points, min_spread: float):
    base = np.asarray(base_points, dtype=float)
    table = np.asarray(table_points, dtype=float)
    if base.ndim != 2 or base.shape[1] != 3 or base.shape != table.shape:
        raise ValueError(f'base and table points must both be (N, 3), got {base.shape} and {table.shape}')
    if not (np.all(np.isfinite(base)) and np.all(np.isfinite(table))):
        raise ValueError('the touched points must be finite')
    if len(base) < 3:
        raise ValueError(f'a base fit needs at least 3 touched points, got {len(base)}')
    for name, pts in (('table', table), ('base', base)):
        s = np.linalg.svd(pts - pts.mean(axis=0), compute_uv=False)
        if s[1] / math.sqrt(len(pts)) < min_spread:
            raise ValueError(f'the touched points are collinear in {name} (spread across their '
                             f'line {1000.0 * s[1] / math.sqrt(len(pts)):.1f} mm, at least '
                             f'{1000.0 * min_spread:.1f} mm needed)')
    return base, table


def _result(R, t, base, table, method) -> BaseFit:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    residuals = np.linalg.norm(base @ R.T + t - table, axis=1)
    return BaseFit(T, residuals, method)


def fit_rigid(base_points, table_points, min_spread: float = 0.01) -> BaseFit:
    """Least-squares rotation and translation taking the base points onto the table points
    (Kabsch, det R = +1). ValueError for fewer than 3 points or collinear ones (their spread
    across the best line under `min_spread` m, rms)."""
    base, table = _pairs(base_points, table_points, min_spread)
    cb, ct = base.mean(axis=0), table.mean(axis=0)
    H = (base - cb).T @ (table - ct)
    U, _, Vt = np.linalg.svd(H)
    sign = np.sign(np.linalg.det(Vt.T @ U.T)) or 1.0
    R = Vt.T @ np.diag([1.0, 1.0, sign]) @ U.T
    return _result(R, ct - R @ cb, base, table, 'rigid')


def fit_planar(base_points, table_points, min_spread: float = 0.01) -> BaseFit:
    """Like fit_rigid with base z = table z: the yaw from the points' x, y (2-D Kabsch), the
    translation from the centroids."""
    base, table = _pairs(base_points, table_points, min_spread)
    cb, ct = base.mean(axis=0), table.mean(axis=0)
    b, t = base[:, :2] - cb[:2], table[:, :2] - ct[:2]
    yaw = math.atan2(float(np.sum(b[:, 0] * t[:, 1] - b[:, 1] * t[:, 0])), float(np.sum(b * t)))
    c, s = math.cos(yaw), math.sin(yaw)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return _result(R, ct - R @ cb, base, table, 'planar')


FITS = {'rigid': fit_rigid, 'planar': fit_planar}


def load_touched_points(path, corner_points: np.ndarray):
    """(base (N, 3), table (N, 3)) of a touched-points file (format in the module docstring);
    `corner_points` are the board corners' table coordinates by id. ValueError with the reason."""
    try:
        with open(path) as f:
            data = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as err:
        raise ValueError(f'{path}: cannot read the touched points: {err}') from None
    points = data.get('points') if isinstance(data, dict) else None
    if not isinstance(points, list):
        raise ValueError(f"{path}: expected a mapping with a list 'points'")
    base, table = [], []
    for i, p in enumerate(points):
        if not isinstance(p, dict) or 'base' not in p or ('table' in p) == ('corner' in p):
            raise ValueError(f"{path}: point {i} needs 'base' and one of 'table' or 'corner'")
        if 'corner' in p:
            corner = p['corner']
            if not isinstance(corner, int) or not 0 <= corner < len(corner_points):
                raise ValueError(f'{path}: point {i}: corner {corner!r} is not a corner id of the '
                                 f'board (0..{len(corner_points) - 1})')
            table.append(corner_points[corner])
        else:
            table.append(p['table'])
        base.append(p['base'])
    try:
        base, table = np.asarray(base, dtype=float), np.asarray(table, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f'{path}: base and table points must be lists of 3 numbers') from None
    if base.shape != (len(points), 3) or table.shape != (len(points), 3):
        raise ValueError(f'{path}: base and table points must be lists of 3 numbers')
    return base, table
