"""Mask geometry shared by every part of the project (numpy + OpenCV, no ROS).

Conventions (docs/ARCHITECTURE.md): pixels are (u, v) = (column, row) with integer values at pixel
centres; table points are (x, y) metres in `table`; masks are 2-D arrays, foreground > 0. A camera
maps pixels to the table by intersecting pixel rays with the plane z = plane_height, which for a
pinhole is the homography `H_table_from_pix`.
"""
import collections
import threading
from dataclasses import dataclass, field

import cv2
import numpy as np

from push_perception.contract import PLANE_HEIGHT, PUSHER_RADIUS
from push_perception.dataset_schema import CROP_RESOLUTION, CROP_SIZE
from push_perception.transforms import wrap_angle

PUSH_FORWARD = 0.025
MAX_CAMERA_DISTANCE = 100.0      # m from the table origin: farther cameras are refused
MAX_OUTLINE = 100.0              # m: longer mask outlines on the table mean a wrong camera model


def quat_to_matrix(q_xyzw) -> np.ndarray:
    """Rotation matrix of a quaternion (x, y, z, w); it need not be normalised."""
    x, y, z, w = np.asarray(q_xyzw, dtype=float)
    n = x * x + y * y + z * z + w * w
    if not np.isfinite(n) or n < 1e-12:
        raise ValueError(f'camera quaternion {q_xyzw} is not a rotation')
    s = 2.0 / n
    return np.array([
        [1 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w)],
        [s * (x * y + z * w), 1 - s * (x * x + z * z), s * (y * z - x * w)],
        [s * (x * z - y * w), s * (y * z + x * w), 1 - s * (x * x + y * y)]])


def _apply_h(H: np.ndarray, pts: np.ndarray) -> np.ndarray:
    pts = np.asarray(pts, dtype=float).reshape(-1, 2)
    w = H[2, 0] * pts[:, 0] + H[2, 1] * pts[:, 1] + H[2, 2]
    x = (H[0, 0] * pts[:, 0] + H[0, 1] * pts[:, 1] + H[0, 2]) / w
    y = (H[1, 0] * pts[:, 0] + H[1, 1] * pts[:, 1] + H[1, 2]) / w
    return np.stack([x, y], axis=1)


class CameraModel:
    """Pinhole camera (no distortion) whose pixel rays meet the table plane z = plane_height.

    K: 3x3 intrinsics; cam_pos: optical centre in `table`; cam_quat_xyzw: orientation of
    `camera_optical` (x right, y down, z forward) in `table`.
    """

    def __init__(self, K, width: int, height: int, cam_pos, cam_quat_xyzw, plane_height: float = PLANE_HEIGHT):
        K = np.asarray(K, dtype=float).reshape(3, 3)
        if not np.all(np.isfinite(K)) or K[0, 0] <= 0 or K[1, 1] <= 0 or abs(K[2, 2] - 1.0) > 1e-9:
            raise ValueError(f'camera intrinsics are not a pinhole K: {K.flatten().tolist()}')
        if int(width) <= 0 or int(height) <= 0:
            raise ValueError(f'camera size must be positive, got {width}x{height}')
        pos = np.asarray(cam_pos, dtype=float).reshape(3)
        R = quat_to_matrix(cam_quat_xyzw)
        if not np.all(np.isfinite(pos)) or pos[2] <= plane_height or R[2, 2] >= 0:
            raise ValueError(f'camera at {pos.tolist()} does not look down at the plane z={plane_height}')
        if np.linalg.norm(pos) > MAX_CAMERA_DISTANCE:
            raise ValueError(f'camera at {pos.tolist()} is more than {MAX_CAMERA_DISTANCE} m from the '
                             'table origin')
        self.K, self.width, self.height = K, int(width), int(height)
        self.position, self.rotation, self.plane_height = pos, R, float(plane_height)
        M = np.array([[1.0, 0.0, -pos[0]], [0.0, 1.0, -pos[1]], [0.0, 0.0, plane_height - pos[2]]])
        self.H_pix_from_table = K @ R.T @ M
        self.H_table_from_pix = np.linalg.inv(self.H_pix_from_table)
        if not (np.all(np.isfinite(self.H_pix_from_table)) and np.all(np.isfinite(self.H_table_from_pix))):
            raise ValueError(f'camera at {pos.tolist()} gives no finite mapping to the plane')

    @classmethod
    def from_dict(cls, info: dict, plane_height: float = PLANE_HEIGHT) -> 'CameraModel':
        """From the dict of `push_sim.world.PushWorld.camera_info()` (K, width, height, position, quaternion)."""
        return cls(info['K'], info['width'], info['height'], info['position'], info['quaternion'], plane_height)

    def pixels_to_table(self, uv) -> np.ndarray:
        """(N,2) pixels (u, v) -> (N,2) table points (x, y) on the plane."""
        return _apply_h(self.H_table_from_pix, uv)

    def table_to_pixels(self, xy) -> np.ndarray:
        """(N,2) table points (x, y) on the plane -> (N,2) pixels (u, v)."""
        return _apply_h(self.H_pix_from_table, xy)

    def pixel_areas(self, uv) -> np.ndarray:
        """(N,) table area (m^2) that the pixel centred at each uv covers."""
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        H = self.H_table_from_pix
        w = H[2, 0] * uv[:, 0] + H[2, 1] * uv[:, 1] + H[2, 2]
        return np.abs(np.linalg.det(H) / w ** 3)


@dataclass
class MaskState:
    """What one mask says about the object. Invalid states carry NaN VCOMs and empty contours."""

    valid: bool
    reason: str
    blob_count: int
    vcom: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))
    vcom_px: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))
    area: float = 0.0
    contour: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    normals: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))


class _Memo:
    """A small LRU of pure results keyed by mask bytes (thread-safe): the same mask analysed
    again (the goal or reference mask of an episode every decision, the current mask by
    mask_state and then by the registration) costs a hash instead of the analysis. The values
    are shared: they are never written to."""

    def __init__(self, size: int = 16):
        self._items: collections.OrderedDict = collections.OrderedDict()
        self._size = size
        self._lock = threading.Lock()

    def get(self, key, compute):
        with self._lock:
            if key in self._items:
                self._items.move_to_end(key)
                return self._items[key]
        value = compute()
        with self._lock:
            self._items[key] = value
            while len(self._items) > self._size:
                self._items.popitem(last=False)
        return value


_memo = _Memo(32)


def _mask_key(mask: np.ndarray) -> tuple:
    return mask.shape, mask.dtype.str, mask.tobytes()


def _camera_key(camera: 'CameraModel') -> bytes:
    return camera.H_pix_from_table.tobytes() + camera.H_table_from_pix.tobytes()


def _single_blob(mask, min_blob_area_px: int):
    """(blob bool image or None, blob_count, reason): the one connected component >= min area.
    The blob is shared (memoised by the mask's bytes): read it, never write to it."""
    mask = np.asarray(mask)
    if mask.ndim != 2 or mask.size == 0:
        return None, 0, f'mask must be a non-empty 2-D image, got shape {mask.shape}'
    return _memo.get(('blob', _mask_key(mask), min_blob_area_px),
                     lambda: _find_single_blob(mask, min_blob_area_px))


def _find_single_blob(mask: np.ndarray, min_blob_area_px: int):
    fg = (mask > 0).astype(np.uint8)
    u0, v0, w, h = cv2.boundingRect(fg)       # components labelled inside the foreground's box
    box = fg[v0:v0 + h, u0:u0 + w]
    if box.size:
        n, labels, stats, _ = cv2.connectedComponentsWithStats(box, connectivity=8)
        areas = stats[1:, cv2.CC_STAT_AREA]
    else:
        n, areas = 1, np.zeros(0, dtype=int)
    big = np.flatnonzero(areas >= min_blob_area_px) + 1
    if big.size == 0:
        biggest = int(areas.max()) if areas.size else 0
        return None, 0, f'empty mask: no blob of at least {min_blob_area_px} px (largest {biggest} px)'
    if big.size > 1:
        sizes = ', '.join(str(int(a)) for a in sorted(areas[big - 1], reverse=True))
        return None, int(big.size), f'{big.size} blobs of at least {min_blob_area_px} px ({sizes} px)'
    blob = np.zeros(fg.shape, dtype=bool)
    blob[v0:v0 + h, u0:u0 + w] = labels == big[0] if n > 2 else box
    blob.setflags(write=False)
    return blob, 1, ''


def _foreground(blob: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """np.nonzero(blob), searched in the blob's bounding box only."""
    u0, v0, w, h = cv2.boundingRect(blob.view(np.uint8))
    v, u = np.nonzero(blob[v0:v0 + h, u0:u0 + w])
    return v + v0, u + u0


def _vcom_area(blob: np.ndarray, camera: CameraModel):
    """Area-weighted table centroid (2,) and table area (m^2) of the foreground pixels."""
    v, u = _foreground(blob)
    uv = np.stack([u, v], axis=1).astype(float)
    w = camera.pixel_areas(uv)
    xy = camera.pixels_to_table(uv)
    area = float(w.sum())
    return (w[:, None] * xy).sum(axis=0) / area, area


def _blob_vcom_area(blob: np.ndarray, camera: CameraModel):
    """_vcom_area of a blob from _single_blob, memoised (the VCOM is shared: never write to it)."""
    def compute():
        vcom, area = _vcom_area(blob, camera)
        vcom.setflags(write=False)
        return vcom, area
    return _memo.get(('vcom', _mask_key(blob), _camera_key(camera)), compute)


def _resample_closed(pts: np.ndarray, spacing: float) -> np.ndarray:
    """A closed polyline resampled to n points at (near) uniform arc-length spacing."""
    closed = np.vstack([pts, pts[:1]])
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(closed, axis=0), axis=1))])
    n = max(8, int(round(s[-1] / spacing)))
    t = np.arange(n) * (s[-1] / n)
    return np.stack([np.interp(t, s, closed[:, 0]), np.interp(t, s, closed[:, 1])], axis=1)


def contour_normals(contour: np.ndarray, half_window: int = 3) -> np.ndarray:
    """Outward unit normals of a CCW closed contour, tangents averaged over +-half_window points."""
    t = np.zeros_like(contour)
    for j in range(1, max(1, half_window) + 1):
        t += np.roll(contour, -j, axis=0) - np.roll(contour, j, axis=0)
    n = np.stack([t[:, 1], -t[:, 0]], axis=1)
    return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)


def _signed_area(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


_UPSAMPLE = 4


def _subpixel_outline(blob: np.ndarray, blur_px: float) -> np.ndarray:
    """(M,2) pixel (u, v) outline of a blob along its 0.5 iso-line, in 1/_UPSAMPLE pixel steps.

    The blob's bounding box is blurred by blur_px, upsampled bilinearly and thresholded at half, which
    puts straight edges on the pixel edges and smooths the staircase; points are the boundary
    sub-pixel centres.
    """
    u, v, w, h = cv2.boundingRect(blob.view(np.uint8))
    u0, v0 = max(u - 1, 0), max(v - 1, 0)
    crop = np.pad(blob[v0:v + h + 1, u0:u + w + 1].astype(np.float32), 3)
    if blur_px > 0:
        crop = cv2.GaussianBlur(crop, (0, 0), blur_px)
    up = cv2.resize(crop, None, fx=_UPSAMPLE, fy=_UPSAMPLE, interpolation=cv2.INTER_LINEAR)
    contours, _ = cv2.findContours((up >= 0.5).astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    pts = max(contours, key=len).reshape(-1, 2).astype(float)
    return (pts + 0.5) / _UPSAMPLE - 0.5 - 3 + [u0, v0]


def mask_state(mask, camera: CameraModel, min_blob_area_px: int = 20, contour_spacing: float = 0.003,
               normal_smoothing: float = 0.012, edge_blur_px: float = 0.5) -> MaskState:
    """VCOM, area, outer contour (CCW in `table`) and outward normals of a one-blob mask.

    Components smaller than min_blob_area_px are ignored as noise; blob_count counts the others.
    The contour is the mask's 0.5 iso-line (on the pixel edges, staircase smoothed), resampled
    every contour_spacing metres (edge_blur_px Gaussian blur first); normals average the tangent over
    +-normal_smoothing metres. At 3 mm per pixel expect normals within ~2 deg (median) and ~6 deg
    (worst) of the true ones on flat faces, and corners cut by up to ~1 pixel.
    """
    blob, count, reason = _single_blob(mask, min_blob_area_px)
    if blob is None:
        return MaskState(False, reason, count)
    vcom, area = _blob_vcom_area(blob, camera)
    vcom = vcom.copy()
    pts = camera.pixels_to_table(_subpixel_outline(blob, edge_blur_px))
    perimeter = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
    if not (np.isfinite(perimeter) and np.isfinite(area) and area > 0):
        return MaskState(False, 'the mask does not map to a finite area on the table plane '
                                '(camera model degenerate for it)', 1)
    if perimeter > MAX_OUTLINE:
        return MaskState(False, f'the outline is {perimeter:.3g} m long on the table: more than '
                                f'{MAX_OUTLINE} m (camera model implausible)', 1)
    if _signed_area(pts) < 0:
        pts = pts[::-1]
    pts = _resample_closed(pts, contour_spacing)
    normals = contour_normals(pts, int(round(normal_smoothing / contour_spacing)))
    inset = 0.5 / _UPSAMPLE * np.sqrt(area / np.count_nonzero(blob))
    contour = pts + inset * normals
    vcom_px = camera.table_to_pixels(vcom[None])[0]
    return MaskState(True, '', 1, vcom, vcom_px, area, contour, normals)


@dataclass
class Contacts:
    """First contacts of a batch of pushes; points, normals are NaN and travel inf where touch is False."""

    touch: np.ndarray            # (N,) bool: the pusher meets the object on the segment
    point: np.ndarray            # (N,2) contact point on the contour (m, `table`)
    normal: np.ndarray           # (N,2) outward unit contour normal there
    travel: np.ndarray           # (N,) distance of the pusher centre along the segment at contact
    start_overlaps: np.ndarray   # (N,) bool: the pusher already overlaps the object at the start


def _interp_normals(normals: np.ndarray, idx: np.ndarray, t: np.ndarray) -> np.ndarray:
    n = (1 - t)[:, None] * normals[idx] + t[:, None] * normals[(idx + 1) % len(normals)]
    return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)


def inside_polygon(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """(N,) whether each point lies inside the closed polygon (crossing-number test)."""
    a, b = poly[None, :, :], np.roll(poly, -1, axis=0)[None, :, :]
    px, py = points[:, None, 0], points[:, None, 1]
    crosses = (a[..., 1] > py) != (b[..., 1] > py)
    with np.errstate(divide='ignore', invalid='ignore'):
        xi = a[..., 0] + (py - a[..., 1]) * (b[..., 0] - a[..., 0]) / (b[..., 1] - a[..., 1])
    return (np.count_nonzero(crosses & (px < xi), axis=1) % 2) == 1


_SCREEN_MARGIN = 1e-9          # m: the screens below keep everything this close to their bounds


def first_contacts(contour, normals, starts, ends, radius: float = PUSHER_RADIUS) -> Contacts:
    """Where a disc of `radius` moving from each start to its end first touches the contour polygon.

    Exact for the polygon: the disc centre's path is intersected with the polygon grown by radius
    (edges offset outward, discs at vertices). A start that already overlaps gets travel 0 and the
    closest contour point. Only the (push, edge) pairs whose edge reaches into the strip of
    half-width radius around the push line are evaluated (compiled: `contact_kernels`), and
    only starts near the polygon's bounding box are tested for overlap: the results are those of
    evaluating every pair.
    """
    P = np.asarray(contour, dtype=float)
    nrm = np.asarray(normals, dtype=float)
    S = np.atleast_2d(np.asarray(starts, dtype=float))
    D = np.atleast_2d(np.asarray(ends, dtype=float)) - S
    length = np.linalg.norm(D, axis=1)
    d = D / np.where(length > 0, length, 1.0)[:, None]
    E = np.roll(P, -1, axis=0) - P
    elen = np.maximum(np.linalg.norm(E, axis=1), 1e-12)
    u = E / elen[:, None]
    ne = np.stack([u[:, 1], -u[:, 0]], axis=1)
    n_push = len(S)

    # Only edges with a vertex within the strip of half-width radius around the push line can be
    # met, as an offset edge or at that vertex: the kernel tests those pairs alone. (Imported here:
    # numba's import costs a process that never asks for a contact half a second.)
    from push_perception.contact_kernels import first_hits
    bound = radius + _SCREEN_MARGIN
    se, ie, t_edge, sv, iv = first_hits(P, ne, u, elen, S, d, length, radius, bound)
    use_edge = se <= sv
    travel = np.where(use_edge, se, sv)
    se = np.where(np.isfinite(se), se, 0.0)
    point = np.where(use_edge[:, None], S + se[:, None] * d - radius * ne[ie], P[iv])
    normal = np.where(use_edge[:, None], _interp_normals(nrm, ie, t_edge), nrm[iv])

    overlaps = np.zeros(n_push, dtype=bool)
    near = np.flatnonzero(np.all((S >= P.min(axis=0) - bound) & (S <= P.max(axis=0) + bound), axis=1))
    if len(near):
        o, i_c, t_c, c_pt = _start_overlaps(P, E, elen, u, S[near], radius)
        overlaps[near] = o
        hit = near[o]
        travel[hit] = 0.0
        point[hit] = c_pt[o]
        normal[hit] = _interp_normals(nrm, i_c[o], t_c[o])

    touch = travel <= length
    point[~touch] = np.nan
    normal[~touch] = np.nan
    travel[~touch] = np.inf
    return Contacts(touch, point, normal, travel, overlaps)


def _start_overlaps(P, E, elen, u, S, radius: float):
    """(overlaps (N,), closest edge (N,), its parameter (N,), closest contour point (N,2)) of starts S."""
    wx = S[:, None, 0] - P[None, :, 0]
    wy = S[:, None, 1] - P[None, :, 1]
    tc = np.clip((wx * u[None, :, 0] + wy * u[None, :, 1]) / elen, 0, 1)
    cx, cy = P[None, :, 0] + tc * E[None, :, 0], P[None, :, 1] + tc * E[None, :, 1]
    dist2 = (S[:, None, 0] - cx) ** 2 + (S[:, None, 1] - cy) ** 2
    rows = np.arange(len(S))
    ic = np.argmin(dist2, axis=1)
    overlaps = (dist2[rows, ic] < radius * radius) | inside_polygon(S, P)
    return overlaps, ic, tc[rows, ic], np.stack([cx[rows, ic], cy[rows, ic]], axis=1)


def push_end(start, direction, contour, normals, forward: float = PUSH_FORWARD,
             radius: float = PUSHER_RADIUS) -> np.ndarray:
    """End point(s) of the convention's push: the pusher centre `forward` beyond its first contact.

    start, direction: (2,) or (N,2), broadcast; returns (2,) or (N,2), NaN where the ray from the
    start along the direction never touches the object.
    """
    single = np.ndim(start) == 1 and np.ndim(direction) == 1
    S, d = np.broadcast_arrays(np.atleast_2d(np.asarray(start, dtype=float)),
                               np.atleast_2d(np.asarray(direction, dtype=float)))
    d = d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
    c = first_contacts(contour, normals, S, S + 10.0 * d, radius)
    end = S + (np.where(c.touch, c.travel, np.nan) + forward)[:, None] * d
    return end[0] if single else end


def clear_starts(contour, starts, directions, clearance: float, step: float = 0.005,
                 max_back: float = 0.10) -> np.ndarray:
    """Starts moved back along -direction until each is `clearance` from every contour point.

    A start just outside a mask can still be close to the real object where the mask cuts a thin
    corner; backing off along the push line keeps the push the same. (N,2); NaN rows where
    max_back is not enough. Squared distances from a matrix product screen the starts first; only
    those within clearance (plus a margin far above its rounding) are measured point by point.
    """
    P = np.asarray(contour, dtype=float)
    out = np.atleast_2d(np.asarray(starts, dtype=float)).copy()
    d = np.atleast_2d(np.asarray(directions, dtype=float))
    d = d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
    centre = P.mean(axis=0)
    Pc = P - centre
    # |x - p|^2 = [x, |x|^2, 1] . [-2 p, 1, |p|^2], with x and p relative to the contour's centre
    to_points = np.vstack([-2.0 * Pc.T, np.ones(len(P)), (Pc * Pc) @ np.ones(2)])
    x = out - centre
    lifted = np.column_stack([x, x[:, 0] * x[:, 0] + x[:, 1] * x[:, 1], np.ones(len(x))])
    close = np.flatnonzero((lifted @ to_points).min(axis=1) < (clearance + _SCREEN_MARGIN) ** 2)
    from push_perception.contact_kernels import back_off
    back_off(P, out, d, close, clearance, step, int(round(max_back / step)) + 1)
    return out


def table_crop(mask, camera: CameraModel, center_xy, size: int = CROP_SIZE, resolution: float = CROP_RESOLUTION,
               interpolation: str = 'linear') -> np.ndarray:
    """(size, size) uint8 0/255 table-aligned crop centred at center_xy; row 0 is +y, columns grow with +x.

    'linear' interpolates the 0/255 mask and thresholds at half (the edge lands on pixel edges);
    'nearest' takes the nearest pixel.
    """
    c = (size - 1) / 2.0
    cx, cy = float(center_xy[0]), float(center_xy[1])
    table_from_cell = np.array([[resolution, 0.0, cx - c * resolution],
                                [0.0, -resolution, cy + c * resolution],
                                [0.0, 0.0, 1.0]])
    src = np.where(np.asarray(mask) > 0, 255, 0).astype(np.uint8)
    flag = cv2.INTER_NEAREST if interpolation == 'nearest' else cv2.INTER_LINEAR
    out = cv2.warpPerspective(src, camera.H_pix_from_table @ table_from_cell, (size, size),
                              flags=flag | cv2.WARP_INVERSE_MAP, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    return np.where(out >= 128, 255, 0).astype(np.uint8)


def rigid_matrix(dx: float, dy: float, dyaw: float, center) -> np.ndarray:
    """3x3 table transform: rotate by dyaw (CCW about +z) about center, then translate by (dx, dy)."""
    c, s = np.cos(dyaw), np.sin(dyaw)
    px, py = float(center[0]), float(center[1])
    return np.array([[c, -s, px - c * px + s * py + dx],
                     [s, c, py - s * px - c * py + dy],
                     [0.0, 0.0, 1.0]])


def transform_mask(mask, camera: CameraModel, dx: float, dy: float, dyaw: float, center=None) -> np.ndarray:
    """The mask moved rigidly in `table`: rotated by dyaw about its VCOM (or center), then moved by (dx, dy).

    Same image size, uint8 0/255. Raises ValueError for an empty mask when no center is given.
    """
    src = np.where(np.asarray(mask) > 0, 255, 0).astype(np.uint8)
    if center is None:
        if not src.any():
            raise ValueError('cannot transform an empty mask about its VCOM')
        center, _ = _vcom_area(src > 0, camera)
    T = rigid_matrix(dx, dy, dyaw, center)
    H = camera.H_pix_from_table @ np.linalg.inv(T) @ camera.H_table_from_pix
    out = cv2.warpPerspective(src, H, (src.shape[1], src.shape[0]),
                              flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP, borderValue=0)
    return np.where(out >= 128, 255, 0).astype(np.uint8)


@dataclass
class RelPose:
    """Pose of mask b relative to mask a: b = a rotated by dyaw about a's VCOM, then moved by (dx, dy)."""

    dx: float
    dy: float
    dyaw: float              # rad in [-pi, pi)
    overlap: float           # IoU of the VCOM-centred masks after rotating a by dyaw
    ambiguous: bool          # another rotation > ambiguity_sep_deg away fits nearly as well
    second_dyaw: float       # best rotation at least ambiguity_sep_deg from dyaw (rad)
    second_overlap: float


_IOU_CHUNK = 32768           # rotated cells per block of angles: the temporaries stay in cache


def _rotation_ious(crop_a: np.ndarray, crop_b: np.ndarray, resolution: float, angles: np.ndarray) -> np.ndarray:
    """IoU of crop_b with crop_a rotated by each angle (CCW in `table`) about the crop centres."""
    n = crop_a.shape[0]
    c = (n - 1) / 2.0
    ia, ja = np.nonzero(crop_a)
    b = crop_b > 0
    na, nb = len(ia), int(b.sum())
    x, y = ja - c, c - ia                    # cells, table-aligned (row 0 = +y)
    # b inside a border of zeros wide enough for any rotated cell: no bounds test per cell
    m = int(np.ceil(c * (np.sqrt(2.0) - 1.0))) + 2
    width = n + 2 * m
    padded = np.zeros((width, width), dtype=bool)
    padded[m:m + n, m:m + n] = b
    flat = padded.ravel()
    cs_all, sn_all = np.cos(angles)[:, None], np.sin(angles)[:, None]
    hits = np.zeros(len(angles), dtype=np.intp)
    rows = max(1, _IOU_CHUNK // max(na, 1))
    for k in range(0, len(angles), rows):
        cs, sn = cs_all[k:k + rows], sn_all[k:k + rows]
        j = cs * x                           # j = rint(cs x - sn y + c), i = rint(c - (sn x + cs y))
        i = sn * y
        np.rint(np.add(np.subtract(j, i, out=j), c, out=j), out=j)
        np.multiply(sn, x, out=i)
        np.rint(np.subtract(c, np.add(i, cs * y, out=i), out=i), out=i)
        index = i.astype(np.intp)
        index *= width
        index += j.astype(np.intp)
        index += m * (width + 1)
        hits[k:k + rows] = np.count_nonzero(flat[index], axis=1)
    return hits / np.maximum(na + nb - hits, 1)


class _CentredPair:
    """Two single-blob masks and their VCOM-centred table crops (ValueError if a mask is not one blob)."""

    def __init__(self, mask_a, mask_b, camera: CameraModel, min_blob_area_px: int = 20):
        blobs = []
        for name, m in (('a', mask_a), ('b', mask_b)):
            blob, _, reason = _single_blob(m, min_blob_area_px)
            if blob is None:
                raise ValueError(f'mask {name}: {reason}')
            blobs.append(_memo.get(('centred', _mask_key(blob), _camera_key(camera)),
                                   lambda: self._centred(blob, camera)))
        (self.blob_a, self.vcom_a, ra, self.pixel), (self.blob_b, self.vcom_b, rb, _) = blobs
        self.reach = max(ra, rb)
        self.camera = camera

    @staticmethod
    def _centred(blob: np.ndarray, camera: CameraModel) -> tuple:
        """(blob, VCOM, reach of its bounding box from the VCOM, pixel size) of one blob."""
        u, v, w, h = cv2.boundingRect(blob.view(np.uint8))
        corners = np.array([[u - 1, v - 1], [u + w, v - 1], [u - 1, v + h], [u + w, v + h]], dtype=float)
        vcom, area = _blob_vcom_area(blob, camera)
        reach = np.linalg.norm(camera.pixels_to_table(corners) - vcom, axis=1).max()
        return blob, vcom, reach, np.sqrt(area / np.count_nonzero(blob))

    def crops(self, res: float):
        size = int(np.ceil(2 * self.reach / res)) + 3
        return (self._crop(self.blob_a, self.vcom_a, size, res),
                self._crop(self.blob_b, self.vcom_b, size, res))

    def _crop(self, blob, vcom, size: int, res: float) -> np.ndarray:
        return _memo.get(('crop', _mask_key(blob), _camera_key(self.camera), size, res),
                         lambda: table_crop(blob, self.camera, vcom, size, res))


def register_near(mask_a, mask_b, camera: CameraModel, expected: float, window_deg: float = 40.0,
                  step_deg: float = 0.5, coarse_step_deg: float = 2.0) -> tuple[float, float]:
    """(dyaw, IoU): the rotation of mask b relative to mask a that fits best within +-window_deg of
    `expected` (rad), every step_deg. Unambiguous for shapes whose other matches lie farther away
    (tracking). Searched every coarse_step_deg first, then every step_deg within one coarse step
    of the best: a quarter of the angles, the same answer unless two matches inside the window
    fit within a coarse step's rounding of each other."""
    pair = _CentredPair(mask_a, mask_b, camera)
    fa, fb = pair.crops(pair.pixel / 2)
    coarse = np.arange(-window_deg, window_deg + 1e-9, coarse_step_deg)
    best = coarse[int(np.argmax(_rotation_ious(fa, fb, pair.pixel / 2, expected + np.deg2rad(coarse))))]
    fine = np.arange(-window_deg, window_deg + 1e-9, step_deg)
    fine = np.deg2rad(fine[np.abs(fine - best) <= coarse_step_deg + 1e-9])
    ious = _rotation_ious(fa, fb, pair.pixel / 2, expected + fine)
    k = int(np.argmax(ious))
    return float(wrap_angle(expected + fine[k])), float(ious[k])


def relative_pose(mask_a, mask_b, camera: CameraModel, coarse_step_deg: float = 2.0,
                  fine_step_deg: float = 0.25, ambiguity_sep_deg: float = 20.0,
                  ambiguity_margin: float = 0.04, min_blob_area_px: int = 20) -> RelPose:
    """Relative pose of two masks of the same object: VCOM difference + IoU rotation search.

    Coarse search over [-180, 180) every coarse_step_deg on coarse VCOM-centred table crops, then
    refinement every fine_step_deg on half-pixel crops around the best peak and around the best other
    peak at least ambiguity_sep_deg away; ambiguous when that one's IoU is within ambiguity_margin.
    Raises ValueError (with the reason) when either mask is not a single blob.
    """
    pair = _CentredPair(mask_a, mask_b, camera, min_blob_area_px)
    pix, reach, crops = pair.pixel, pair.reach, pair.crops
    va, vb = pair.vcom_a, pair.vcom_b

    coarse_res = max(pix, 2 * reach / 40)
    ca, cb = crops(coarse_res)
    angles = np.deg2rad(np.arange(-180.0, 180.0, coarse_step_deg))
    iou = _rotation_ious(ca, cb, coarse_res, angles)
    best = int(np.argmax(iou))
    far = np.abs(wrap_angle(angles - angles[best])) > np.deg2rad(ambiguity_sep_deg)
    peaks = far & (iou >= np.roll(iou, 1)) & (iou >= np.roll(iou, -1))
    pool = peaks if peaks.any() else far
    second = int(np.flatnonzero(pool)[np.argmax(iou[pool])])

    fa, fb = crops(pix / 2)
    offsets = np.deg2rad(np.arange(-coarse_step_deg, coarse_step_deg + 1e-9, fine_step_deg))

    def refine(a0):
        ious = _rotation_ious(fa, fb, pix / 2, a0 + offsets)
        k = int(np.argmax(ious))
        return float(wrap_angle(a0 + offsets[k])), float(ious[k])

    dyaw, overlap = refine(angles[best])
    dyaw2, overlap2 = refine(angles[second])
    if overlap2 > overlap:
        dyaw, overlap, dyaw2, overlap2 = dyaw2, overlap2, dyaw, overlap
    d = vb - va
    return RelPose(float(d[0]), float(d[1]), dyaw, overlap, bool(overlap2 >= overlap - ambiguity_margin),
                   dyaw2, overlap2)


def fde_features(end, contact, normal, vcom, pcom, area) -> np.ndarray:
    """(N,11) float32 FDE input: [end - vcom, contact - vcom, normal, vcom, pcom - vcom, area] (metres).

    end, contact, normal: (N,2) or (2,); vcom, pcom: (2,) or (N,2); area: scalar or (N,).
    """
    end, contact, normal, vcom, pcom = (np.atleast_2d(np.asarray(a, dtype=float))
                                        for a in (end, contact, normal, vcom, pcom))
    n = max(len(end), len(contact), len(normal), len(vcom), len(pcom), np.size(area))
    area = np.broadcast_to(np.asarray(area, dtype=float).reshape(-1, 1), (n, 1))
    cols = [end - vcom, contact - vcom, normal, vcom, pcom - vcom]
    cols = [np.broadcast_to(c, (n, 2)) for c in cols]
    return np.concatenate(cols + [area], axis=1).astype(np.float32)
