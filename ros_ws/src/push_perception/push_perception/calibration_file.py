"""The table calibration file: read and write (ROS-free).

```yaml
camera_pose:                  # pose of camera_optical in table
  position: [x, y, z]         # m
  orientation: [qx, qy, qz, qw]
table_plane: {normal: [nx, ny, nz], offset: d}   # in the camera frame: n.p + d = 0 (m), n unit
                              # towards the camera (d > 0: the camera's distance to the table)
robot_base: {position: [x, y, z], orientation: [qx, qy, qz, qw], rms_m: r, max_m: m, points: n}
                              # optional: the robot's `base` frame in table, with its fit residuals
quality: {reprojection_rms_px: ..., corners: ..., plane_rms_m: ..., ...}   # optional
board: {squares: [nx, ny], square_length: m, marker_length: m, dictionary: DICT_5X5_100}  # optional
```
`load_calibration` returns the same structure with numpy arrays for the vectors (quaternions
normalised) and raises ValueError with the reason for a malformed file.
"""
from __future__ import annotations

import math
import os
import pathlib
import tempfile

import numpy as np
import yaml

from push_perception.geometry import quat_to_matrix

HEADER = '# Table calibration: pose of camera_optical in table (push_perception calibrate)\n'


def quaternion_from_matrix(R: np.ndarray) -> np.ndarray:
    """(x, y, z, w) of a rotation matrix, w >= 0."""
    R = np.asarray(R, dtype=float)[:3, :3]
    trace = np.trace(R)
    if trace > 0.0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(max(1.0 + R[i, i] - R[j, j] - R[k, k], 1e-12))
        q = [0.0, 0.0, 0.0, (R[k, j] - R[j, k]) / s]
        q[i] = 0.25 * s
        q[j] = (R[j, i] + R[i, j]) / s
        q[k] = (R[k, i] + R[i, k]) / s
    q = np.asarray(q)
    q /= np.linalg.norm(q)
    return -q if q[3] < 0 else q


def pose_matrix(position, orientation) -> np.ndarray:
    """4x4 transform of a position and an (x, y, z, w) quaternion."""
    T = np.eye(4)
    T[:3, :3] = quat_to_matrix(orientation)
    T[:3, 3] = np.asarray(position, dtype=float).reshape(3)
    return T


def _pose_dict(T) -> dict:
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise ValueError(f'a pose must be a finite 4x4 transform, got shape {T.shape}')
    return {'position': [float(v) for v in T[:3, 3]],
            'orientation': [float(v) for v in quaternion_from_matrix(T[:3, :3])]}


def _plain(value):
    """numpy scalars and arrays inside dicts and lists as plain Python values (for YAML)."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def save_calibration(path, camera_pose, table_plane, quality: dict | None = None,
                     board: dict | None = None, robot_base=None, robot_base_fit: dict | None = None) -> None:
    """Write the file: `camera_pose` and `robot_base` are 4x4 transforms (pose in table),
    `table_plane` is (normal, offset) in the camera frame, `robot_base_fit` extra numbers of the
    base fit (rms_m, max_m, points). The file is replaced atomically."""
    normal, offset = table_plane
    data = {'camera_pose': _pose_dict(camera_pose),
            'table_plane': {'normal': [float(v) for v in np.asarray(normal, dtype=float).reshape(3)],
                            'offset': float(offset)}}
    if robot_base is not None:
        data['robot_base'] = {**_pose_dict(robot_base), **_plain(robot_base_fit or {})}
    if quality:
        data['quality'] = _plain(quality)
    if board:
        data['board'] = _plain(board)
    text = HEADER + yaml.safe_dump(data, default_flow_style=None, sort_keys=False)
    _validate(yaml.safe_load(text), str(path))
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f'.{path.name}.')
    try:
        with os.fdopen(fd, 'w') as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def _vector(section: dict, key: str, n: int, where: str) -> np.ndarray:
    if key not in section:
        raise ValueError(f"{where}: missing '{key}'")
    try:
        v = np.asarray(section[key], dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{where}: '{key}' must be a list of {n} numbers, got {section[key]!r}") from None
    if v.shape != (n,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{where}: '{key}' must be a list of {n} finite numbers, got {section[key]!r}")
    return v


def _section(data: dict, key: str, where: str) -> dict:
    section = data.get(key)
    if not isinstance(section, dict):
        raise ValueError(f"{where}: '{key}' must be a mapping, got {section!r}")
    return section


def _pose(data: dict, key: str, where: str) -> dict:
    section = _section(data, key, where)
    position = _vector(section, 'position', 3, f'{where}: {key}')
    orientation = _vector(section, 'orientation', 4, f'{where}: {key}')
    norm = float(np.linalg.norm(orientation))
    if abs(norm - 1.0) > 1e-3:
        raise ValueError(f'{where}: {key}: orientation {orientation.tolist()} is not a unit '
                         f'quaternion (norm {norm:.4f})')
    extra = {k: v for k, v in section.items() if k not in ('position', 'orientation')}
    return {**extra, 'position': position, 'orientation': orientation / norm}


def _validate(data, where: str) -> dict:
    if not isinstance(data, dict):
        raise ValueError(f'{where}: a calibration file must be a YAML mapping, got {type(data).__name__}')
    out = dict(data)
    out['camera_pose'] = _pose(data, 'camera_pose', where)
    plane = _section(data, 'table_plane', where)
    normal = _vector(plane, 'normal', 3, f'{where}: table_plane')
    if abs(np.linalg.norm(normal) - 1.0) > 1e-3:
        raise ValueError(f'{where}: table_plane: normal {normal.tolist()} is not a unit vector')
    offset = plane.get('offset')
    if isinstance(offset, bool) or not isinstance(offset, (int, float)) or not math.isfinite(offset):
        raise ValueError(f"{where}: table_plane: 'offset' must be a finite number, got {offset!r}")
    out['table_plane'] = {'normal': normal / np.linalg.norm(normal), 'offset': float(offset)}
    if 'robot_base' in data:
        out['robot_base'] = _pose(data, 'robot_base', where)
    if 'quality' in data:
        _section(data, 'quality', where)
    if 'board' in data:
        board = _section(data, 'board', where)
        squares = board.get('squares')
        if (not isinstance(squares, list) or len(squares) != 2
                or not all(isinstance(s, int) and s >= 2 for s in squares)):
            raise ValueError(f"{where}: board: 'squares' must be two integers >= 2, got {squares!r}")
        for key in ('square_length', 'marker_length'):
            value = board.get(key)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
                raise ValueError(f"{where}: board: '{key}' must be a positive number, got {value!r}")
        if not isinstance(board.get('dictionary'), str):
            raise ValueError(f"{where}: board: 'dictionary' must be a name such as DICT_5X5_100")
    return out


def load_calibration(path) -> dict:
    """The file as a dict (camera_pose and robot_base: {'position': (3,), 'orientation': (4,)};
    table_plane: {'normal': (3,), 'offset': float}; quality and board as written); ValueError
    with the reason for a missing or malformed file."""
    try:
        text = pathlib.Path(path).read_text()
    except OSError as err:
        raise ValueError(f'{path}: cannot read the calibration file: {err.strerror}') from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise ValueError(f'{path}: not valid YAML: {err}') from None
    return _validate(data, str(path))
