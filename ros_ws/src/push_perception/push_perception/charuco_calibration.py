"""The pose of `camera_optical` in `table` from one colour image and an aligned depth image of a
ChArUco board lying on the table (ROS-free).

Method:
1. Detect the board's chessboard corners with OpenCV 5's `cv2.aruco.CharucoDetector`
   (sub-pixel refined); corner pixels are undistorted with the CameraInfo's D when it is non-zero,
   so everything after works with the pinhole K.
2. Free PnP (IPPE for a planar target, then Levenberg-Marquardt) of the corners against the
   board's `getChessboardCorners()`: the board in the camera frame, its reprojection RMS and its
   covariance sigma^2 (J^T J)^-1. A small board alone leaves tilt and shift poorly separated.
3. The table plane in the camera frame from depth: the depth pixels inside the board's outline
   (projected through the PnP pose, inset by a margin) are back-projected, a RANSAC plane
   separates outliers, and a least-squares (SVD) fit on the inliers gives n.p + d = 0 with n
   pointing to the camera (d = the camera's distance to the plane) and its covariance.
4. Plane-constrained PnP: the board's z axis is set to -n and its origin onto the plane, which
   fixes tilt and height; only the in-plane position and the yaw (x, y, yaw of the board in the
   plane) are re-fitted by Gauss-Newton on the corners' reprojection error.
5. T_table_camera = board_to_table() . T_board_camera (`charuco_frame`); its position and
   orientation std combine the 3-parameter fit's covariance with the plane's (propagated by
   re-fitting under perturbed planes).

Depth is aligned to colour, 16UC1 millimetres (0 = none) or 32FC1 metres (NaN = none);
`average_depth` averages several frames' valid readings per pixel.

Every failure raises CalibrationError with the reason: no board found, too few corners, depth
missing or not aligned, a degenerate plane, a plane that disagrees with the board.
"""
from __future__ import annotations

import dataclasses
import math

import cv2
import numpy as np

from push_perception import charuco_frame


class CalibrationError(ValueError):
    """A calibration that cannot be made; the message says why."""


@dataclasses.dataclass(frozen=True)
class BoardSpec:
    """A ChArUco board: squares (columns, rows), lengths in metres, an OpenCV dictionary name."""

    squares: tuple = charuco_frame.SQUARES
    square_length: float = charuco_frame.SQUARE_LENGTH
    marker_length: float = charuco_frame.MARKER_LENGTH
    dictionary: str = charuco_frame.DICTIONARY

    def make(self) -> cv2.aruco.CharucoBoard:
        """The OpenCV board; ValueError for an unknown dictionary or inconsistent lengths."""
        if not self.dictionary.startswith('DICT_') or not hasattr(cv2.aruco, self.dictionary):
            raise ValueError(f"unknown ArUco dictionary '{self.dictionary}'")
        if not 0.0 < self.marker_length < self.square_length:
            raise ValueError(f'marker length {self.marker_length} must be positive and smaller '
                             f'than the square length {self.square_length}')
        nx, ny = (int(s) for s in self.squares)
        if nx < 2 or ny < 2:
            raise ValueError(f'a ChArUco board needs at least 2 x 2 squares, got {nx} x {ny}')
        dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, self.dictionary))
        return cv2.aruco.CharucoBoard((nx, ny), float(self.square_length),
                                      float(self.marker_length), dictionary)

    def to_table(self) -> np.ndarray:
        """T_table_board: board coordinates -> table (charuco_frame.board_to_table)."""
        return charuco_frame.board_to_table(tuple(int(s) for s in self.squares), float(self.square_length))

    def as_dict(self) -> dict:
        return {'squares': [int(s) for s in self.squares], 'square_length': float(self.square_length),
                'marker_length': float(self.marker_length), 'dictionary': self.dictionary}


@dataclasses.dataclass(frozen=True)
class Plane:
    """n.p + d = 0 in the camera frame (n unit, towards the camera), fitted to depth points."""

    normal: np.ndarray
    offset: float
    rms: float              # m, of the inliers' distances
    inliers: int
    points: int             # valid depth points tried
    centroid: np.ndarray    # of the inliers
    tilt_cov: np.ndarray    # 2x2, rad^2: the normal's turn towards `basis` columns
    offset_std: float       # m, of the plane's distance at the centroid
    basis: np.ndarray       # 3x2: two unit vectors in the plane


@dataclasses.dataclass(frozen=True)
class Calibration:
    """The result: the pose of camera_optical in table (4x4), the plane, the numbers of its quality."""

    T_table_camera: np.ndarray
    T_camera_board: np.ndarray
    plane: Plane
    quality: dict
    T_table_camera_pnp: np.ndarray      # the free PnP's pose, before the plane constraint


def corner_table_points(board: BoardSpec) -> np.ndarray:
    """(N, 3) table coordinates of the board's chessboard corners, by corner id."""
    corners = np.asarray(board.make().getChessboardCorners(), dtype=float)
    T = board.to_table()
    return corners @ T[:3, :3].T + T[:3, 3]


def to_gray(image: np.ndarray) -> np.ndarray:
    """A uint8 grey image of a (h, w) grey or (h, w, 3) RGB / (h, w, 4) RGBA image."""
    image = np.asarray(image)
    if image.ndim == 3 and image.shape[2] in (3, 4):
        image = cv2.cvtColor(np.ascontiguousarray(image[:, :, :3]), cv2.COLOR_RGB2GRAY)
    if image.ndim != 2:
        raise CalibrationError(f'colour image must be (h, w) or (h, w, 3), got shape {image.shape}')
    if image.dtype != np.uint8:
        raise CalibrationError(f'colour image must be uint8, got {image.dtype}')
    return image


def depth_to_metres(depth: np.ndarray) -> np.ndarray:
    """float64 metres of a 16UC1 millimetre (0 = none) or a 32FC1 metre (NaN = none) depth image;
    NaN where there is no depth."""
    depth = np.asarray(depth)
    if depth.ndim != 2:
        raise CalibrationError(f'depth image must be 2-D, got shape {depth.shape}')
    if depth.dtype == np.uint16:
        metres = depth.astype(float) / 1000.0
        metres[depth == 0] = np.nan
        return metres
    if depth.dtype in (np.float32, np.float64):
        metres = depth.astype(float)
        metres[~np.isfinite(metres) | (metres <= 0.0)] = np.nan
        return metres
    raise CalibrationError(f'depth must be uint16 millimetres or float metres, got {depth.dtype}')


def average_depth(frames) -> np.ndarray:
    """The per-pixel mean (metres) of the valid values of several depth frames (as depth_to_metres
    takes them); NaN where no frame has depth."""
    stack = np.stack([depth_to_metres(f) for f in frames])
    valid = np.isfinite(stack)
    count = valid.sum(axis=0)
    total = np.where(valid, stack, 0.0).sum(axis=0)
    with np.errstate(invalid='ignore', divide='ignore'):
        return np.where(count > 0, total / np.maximum(count, 1), np.nan)


def detect_corners(gray: np.ndarray, board: cv2.aruco.CharucoBoard, min_corners: int = 6):
    """(ids (N,), pixels (N, 2)) of the board's chessboard corners seen in `gray`."""
    corners, ids, _marker_corners, marker_ids = cv2.aruco.CharucoDetector(board).detectBoard(gray)
    if ids is None or len(ids) == 0:
        markers = 0 if marker_ids is None else len(marker_ids)
        raise CalibrationError(f'no ChArUco board found ({markers} markers of its dictionary seen)')
    if len(ids) < min_corners:
        raise CalibrationError(f'too few board corners: {len(ids)} seen, at least {min_corners} needed')
    ids = ids.ravel().astype(int)
    if board.checkCharucoCornersCollinear(ids.reshape(-1, 1)):
        raise CalibrationError(f'the {len(ids)} board corners seen are collinear')
    return ids, corners.reshape(-1, 2).astype(float)


def undistort_pixels(pixels: np.ndarray, K: np.ndarray, D) -> np.ndarray:
    """Pixels of the distorted image as pixels of the ideal pinhole K (unchanged when D is zero)."""
    D = np.zeros(0) if D is None else np.asarray(D, dtype=float).ravel()
    if not np.any(D):
        return np.asarray(pixels, dtype=float)
    pts = np.asarray(pixels, dtype=np.float64).reshape(-1, 1, 2)
    return cv2.undistortPoints(pts, K, D, P=K).reshape(-1, 2)


def rigid(R: np.ndarray, t) -> np.ndarray:
    """A 4x4 transform of a rotation matrix and a translation."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = np.asarray(t, dtype=float).ravel()
    return T


def project(K: np.ndarray, R: np.ndarray, t: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Pinhole pixels (N, 2) of object points (N, 3) under the pose (R, t) of the object in the camera."""
    p = points @ R.T + t
    uvw = p @ K.T
    return uvw[:, :2] / uvw[:, 2:3]


def solve_pnp(obj: np.ndarray, pixels: np.ndarray, K: np.ndarray):
    """Free PnP of a planar target: (R, t, rms_px, cov) with cov the 6x6 covariance of (rvec, tvec)."""
    zero = np.zeros(5)
    ok, rvec, tvec = cv2.solvePnP(obj, pixels, K, zero, flags=cv2.SOLVEPNP_IPPE)
    if not ok:
        raise CalibrationError('PnP failed on the detected board corners')
    rvec, tvec = cv2.solvePnPRefineLM(obj, pixels, K, zero, rvec, tvec)
    projected, jac = cv2.projectPoints(obj, rvec, tvec, K, zero)
    residual = (projected.reshape(-1, 2) - pixels).ravel()
    J = jac[:, :6]
    dof = max(residual.size - 6, 1)
    sigma2 = float(residual @ residual) / dof
    cov = sigma2 * np.linalg.pinv(J.T @ J)
    R = cv2.Rodrigues(rvec)[0]
    return R, tvec.ravel(), math.sqrt(float(np.mean(np.sum(residual.reshape(-1, 2) ** 2, axis=1)))), cov


def board_outline(board: cv2.aruco.CharucoBoard, inset: float) -> np.ndarray:
    """The board's outer rectangle (4, 3) in its own frame, inset by `inset` metres."""
    nx, ny = board.getChessboardSize()
    L = board.getSquareLength()
    w, h = nx * L, ny * L
    return np.array([[inset, inset, 0.0], [w - inset, inset, 0.0],
                     [w - inset, h - inset, 0.0], [inset, h - inset, 0.0]])


def backproject(depth: np.ndarray, K: np.ndarray, D, mask: np.ndarray) -> np.ndarray:
    """Camera-frame points (N, 3) of the finite depth pixels where `mask` is set."""
    v, u = np.nonzero(mask & np.isfinite(depth))
    z = depth[v, u]
    pix = undistort_pixels(np.column_stack([u, v]).astype(float), K, D)
    x = (pix[:, 0] - K[0, 2]) / K[0, 0]
    y = (pix[:, 1] - K[1, 2]) / K[1, 1]
    return np.column_stack([x * z, y * z, z])


def _plane_of(points: np.ndarray):
    """Least-squares plane (normal towards the origin, offset) of (N, 3) points, and its centroid."""
    centroid = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centroid, full_matrices=False)
    normal = vt[2]
    if normal @ centroid > 0:         # make n point from the plane towards the camera
        normal = -normal
    return normal, -float(normal @ centroid), centroid


def fit_plane(points: np.ndarray, threshold: float = 0.005, iterations: int = 200,
              min_points: int = 300, min_inlier_ratio: float = 0.5, seed: int = 0) -> Plane:
    """RANSAC (`iterations` triples, inliers within `threshold` m) then least squares on the
    inliers, twice; CalibrationError when there are too few points or the plane is degenerate."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    n = len(points)
    if n < min_points:
        raise CalibrationError(f'depth missing: {n} valid depth points in the board region, '
                               f'at least {min_points} needed')
    rng = np.random.default_rng(seed)
    best, best_count = None, -1
    for _ in range(iterations):
        a, b, c = points[rng.choice(n, 3, replace=False)]
        normal = np.cross(b - a, c - a)
        norm = np.linalg.norm(normal)
        if norm < 1e-9:
            continue
        normal /= norm
        count = int(np.count_nonzero(np.abs((points - a) @ normal) < threshold))
        if count > best_count:
            best, best_count = (normal, -float(normal @ a)), count
    if best is None:
        raise CalibrationError('degenerate plane: every depth sample triple is collinear')
    normal, offset = best
    for _ in range(2):
        inliers = np.abs(points @ normal + offset) < threshold
        if np.count_nonzero(inliers) < 3:
            break
        normal, offset, centroid = _plane_of(points[inliers])
    inliers = np.abs(points @ normal + offset) < threshold
    count = int(np.count_nonzero(inliers))
    if count < max(min_points, min_inlier_ratio * n):
        raise CalibrationError(f'degenerate plane: only {count} of {n} depth points '
                               f'({100.0 * count / n:.0f} %) within {threshold * 1000:.1f} mm of a plane')
    inner = points[inliers]
    normal, offset, centroid = _plane_of(inner)
    if offset <= 0.0 or abs(normal @ centroid) / np.linalg.norm(centroid) < math.cos(math.radians(80)):
        raise CalibrationError('degenerate plane: the fitted plane is seen edge-on or passes '
                               'through the camera')
    dist = inner @ normal + offset
    rms = float(np.sqrt(np.mean(dist ** 2)))
    helper = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(normal, helper)
    e1 /= np.linalg.norm(e1)
    basis = np.column_stack([e1, np.cross(normal, e1)])
    q = (inner - centroid) @ basis
    sigma2 = float(dist @ dist) / max(count - 3, 1)
    tilt_cov = sigma2 * np.linalg.inv(q.T @ q)
    return Plane(normal, float(offset), rms, count, n, centroid, tilt_cov,
                 math.sqrt(sigma2 / count), basis)


def _constrained_start(R: np.ndarray, t: np.ndarray, normal: np.ndarray, offset: float):
    """The board pose nearest (R, t) with its z axis = -normal and its origin on the plane."""
    z = -normal
    x = R[:, 0] - (R[:, 0] @ z) * z
    x /= np.linalg.norm(x)
    R0 = np.column_stack([x, np.cross(z, x), z])
    t0 = t - (normal @ t + offset) * normal
    return R0, t0


def _in_plane_pose(R0, t0, params):
    a, b, yaw = params
    c, s = math.cos(yaw), math.sin(yaw)
    Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return R0 @ Rz, t0 + a * R0[:, 0] + b * R0[:, 1]


def _residual(K, R0, t0, params, obj, pixels):
    R, t = _in_plane_pose(R0, t0, params)
    return (project(K, R, t, obj) - pixels).ravel()


def fit_in_plane(K, R, t, normal, offset, obj, pixels, iterations: int = 20):
    """Gauss-Newton over the board's (x, y, yaw) in the plane, from the pose (R, t) made to lie on
    it: (R, t, residual (2N,), covariance of (x, y, yaw))."""
    R0, t0 = _constrained_start(R, t, normal, offset)
    params = np.zeros(3)
    steps = np.array([1e-6, 1e-6, 1e-6])
    for _ in range(iterations):
        r = _residual(K, R0, t0, params, obj, pixels)
        J = np.column_stack([(_residual(K, R0, t0, params + np.eye(3)[i] * steps[i], obj, pixels) - r)
                             / steps[i] for i in range(3)])
        delta = np.linalg.lstsq(J, -r, rcond=None)[0]
        params = params + delta
        if np.max(np.abs(delta)) < 1e-10:
            break
    r = _residual(K, R0, t0, params, obj, pixels)
    sigma2 = float(r @ r) / max(r.size - 3, 1)
    cov = sigma2 * np.linalg.pinv(J.T @ J)
    Rf, tf = _in_plane_pose(R0, t0, params)
    return Rf, tf, r, cov


def _perturbed_plane(plane: Plane, delta):
    """The plane turned by delta[0:2] (rad, towards plane.basis) about its centroid and shifted by
    delta[2] (m) along its normal."""
    normal = plane.normal + plane.basis @ np.asarray(delta[:2])
    normal /= np.linalg.norm(normal)
    return normal, -float(normal @ plane.centroid) + float(delta[2])


def _camera_in_table(T_table_board, R_cb, t_cb) -> np.ndarray:
    return T_table_board @ np.linalg.inv(rigid(R_cb, t_cb))


def rotation_vector(R: np.ndarray) -> np.ndarray:
    """The axis * angle (rad) of a rotation matrix, exact for small angles too (cv2.Rodrigues
    rounds rotations under ~1e-5 rad to zero)."""
    w = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    s = np.linalg.norm(w)
    angle = math.atan2(s, 0.5 * (np.trace(R) - 1.0))
    if s < 1e-12:
        return np.zeros(3) if angle < 1.0 else cv2.Rodrigues(R)[0].ravel()
    if angle > 3.0:                      # near pi the antisymmetric part loses the axis
        return cv2.Rodrigues(R)[0].ravel()
    return w * (angle / s)


def _pose_error(T, T_ref) -> np.ndarray:
    """(position difference (3), rotation vector of T_rot T_ref_rot^T (3)) in the reference's parent frame."""
    return np.concatenate([T[:3, 3] - T_ref[:3, 3], rotation_vector(T[:3, :3] @ T_ref[:3, :3].T)])


def _pose_std(T_ref, T_of, cov_params, steps) -> np.ndarray:
    """Std (6,: position m, rotation rad) of T_of(params) at params = 0, by a numerical Jacobian."""
    J = np.column_stack([_pose_error(T_of(np.eye(len(steps))[i] * steps[i]), T_ref) / steps[i]
                         for i in range(len(steps))])
    return J @ cov_params @ J.T


def workspace_errors(K, T_true: np.ndarray, T_calibrated: np.ndarray, half_size: float = 0.2,
                     step: float = 0.02) -> np.ndarray:
    """Distances (m) between table points of a grid over |x|, |y| <= half_size at z = 0 and
    where their pixels in the TRUE camera land on z = 0 through the CALIBRATED camera (the
    pixel -> table mapping a planner uses)."""
    K = np.asarray(K, dtype=float).reshape(3, 3)
    g = np.arange(-half_size, half_size + 1e-9, step)
    xy = np.array(np.meshgrid(g, g)).reshape(2, -1).T
    points = np.column_stack([xy, np.zeros(len(xy))])
    R, p = T_true[:3, :3], T_true[:3, 3]
    pixels = project(K, R.T, -R.T @ p, points)
    rays = np.column_stack([pixels, np.ones(len(pixels))]) @ np.linalg.inv(K).T @ T_calibrated[:3, :3].T
    origin = T_calibrated[:3, 3]
    hits = origin + rays * (-origin[2] / rays[:, 2:3])
    return np.linalg.norm(hits[:, :2] - xy, axis=1)


def rpy_deg(R: np.ndarray) -> tuple[float, float, float]:
    """Roll, pitch, yaw (deg; R = Rz(yaw) Ry(pitch) Rx(roll)) of a rotation matrix."""
    pitch = math.asin(max(-1.0, min(1.0, -R[2, 0])))
    return (math.degrees(math.atan2(R[2, 1], R[2, 2])), math.degrees(pitch),
            math.degrees(math.atan2(R[1, 0], R[0, 0])))


def calibrate(image: np.ndarray, depth: np.ndarray, K, D=None, board: BoardSpec = BoardSpec(),
              min_corners: int = 8, plane_inset: float | None = None,
              plane_threshold: float = 0.005, max_plane_angle_deg: float = 5.0,
              max_plane_points: int = 40000, seed: int = 0) -> Calibration:
    """Calibrate from a colour image (grey or RGB uint8) and its aligned depth (16UC1 mm or
    32FC1 m, as depth_to_metres takes it); K (3x3) and D (distortion, None or zeros for none) of
    the colour camera. `plane_inset` (m, default half a square) keeps the plane's depth pixels
    clear of the board's edge; the depth plane may differ from the free PnP's board plane by at
    most `max_plane_angle_deg`."""
    K = np.asarray(K, dtype=float).reshape(3, 3)
    gray = to_gray(image)
    metres = depth_to_metres(depth)
    if metres.shape != gray.shape:
        raise CalibrationError(f'depth {metres.shape[1]}x{metres.shape[0]} is not aligned to the '
                               f'colour image {gray.shape[1]}x{gray.shape[0]}')
    cv_board = board.make()
    ids, raw_pixels = detect_corners(gray, cv_board, min_corners)
    pixels = undistort_pixels(raw_pixels, K, D)
    obj = np.asarray(cv_board.getChessboardCorners(), dtype=float)[ids]
    R_pnp, t_pnp, rms_pnp, cov_pnp = solve_pnp(obj, pixels, K)

    inset = 0.5 * board.square_length if plane_inset is None else plane_inset
    D = np.zeros(5) if D is None else np.asarray(D, dtype=float).ravel()
    outline = cv2.projectPoints(board_outline(cv_board, inset), cv2.Rodrigues(R_pnp)[0], t_pnp,
                                K, D)[0].reshape(-1, 2)     # in the raw (distorted) depth image
    mask = np.zeros(gray.shape, np.uint8)
    cv2.fillConvexPoly(mask, np.round(outline).astype(np.int32), 1)
    points = backproject(metres, K, D, mask.astype(bool))
    if len(points) > max_plane_points:
        points = points[np.random.default_rng(seed).choice(len(points), max_plane_points, replace=False)]
    plane = fit_plane(points, threshold=plane_threshold, seed=seed)

    pnp_angle = math.degrees(math.acos(min(1.0, float(-R_pnp[:, 2] @ plane.normal))))
    if pnp_angle > max_plane_angle_deg:
        raise CalibrationError(f'the depth plane is {pnp_angle:.1f} deg off the board pose '
                               f'(at most {max_plane_angle_deg} deg): depth not aligned to colour, '
                               'or the board is not flat on the table')
    R_cb, t_cb, residual, cov_fit = fit_in_plane(K, R_pnp, t_pnp, plane.normal, plane.offset,
                                                  obj, pixels)
    T_table_board = board.to_table()
    T = _camera_in_table(T_table_board, R_cb, t_cb)

    def refit(delta):
        normal, offset = _perturbed_plane(plane, delta)
        R, t, _, _ = fit_in_plane(K, R_cb, t_cb, normal, offset, obj, pixels)
        return _camera_in_table(T_table_board, R, t)

    def shift(params):
        R, t = _in_plane_pose(R_cb, t_cb, params)
        return _camera_in_table(T_table_board, R, t)

    plane_cov = np.zeros((3, 3))
    plane_cov[:2, :2] = plane.tilt_cov
    plane_cov[2, 2] = plane.offset_std ** 2
    cov = (_pose_std(T, refit, plane_cov, np.array([1e-5, 1e-5, 1e-5]))
           + _pose_std(T, shift, cov_fit, np.array([1e-6, 1e-6, 1e-6])))
    T_pnp = _camera_in_table(T_table_board, R_pnp, t_pnp)
    cov_pnp_pose = _pose_std(T_pnp, lambda d: _camera_in_table(
        T_table_board, cv2.Rodrigues(cv2.Rodrigues(R_pnp)[0].ravel() + d[:3])[0], t_pnp + d[3:]),
        cov_pnp, np.full(6, 1e-6))
    rms = math.sqrt(float(np.mean(np.sum(residual.reshape(-1, 2) ** 2, axis=1))))
    std = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    std_pnp = np.sqrt(np.clip(np.diag(cov_pnp_pose), 0.0, None))
    quality = {
        'reprojection_rms_px': float(rms),
        'corners': int(len(ids)),
        'plane_rms_m': float(plane.rms),
        'plane_inliers': int(plane.inliers),
        'plane_points': int(plane.points),
        'position_std_mm': [float(v) * 1000.0 for v in std[:3]],
        'rotation_std_deg': [math.degrees(float(v)) for v in std[3:]],
        'pnp_reprojection_rms_px': float(rms_pnp),
        'pnp_position_std_mm': [float(v) * 1000.0 for v in std_pnp[:3]],
        'pnp_rotation_std_deg': [math.degrees(float(v)) for v in std_pnp[3:]],
        'pnp_plane_angle_deg': float(pnp_angle),
        'pnp_plane_distance_mm': float(plane.normal @ t_pnp + plane.offset) * 1000.0,
    }
    return Calibration(T, rigid(R_cb, t_cb), plane, quality, T_pnp)
