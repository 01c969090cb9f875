"""The object mask from a calibrated RGB-D camera over the table: colour + aligned depth in, the
`/push/mask` the rest of the graph reads out (ROS-free).

Per frame (`RgbdSegmenter.segment`):
1. Distortion: a non-zero plumb_bob / rational_polynomial D is removed by remapping the colour
   (bilinear) and the depth (nearest) onto the pinhole model with the same K and D = 0; the mask
   is in that model, and the node publishes its CameraInfo with D = 0.
2. Heights: every pixel with depth is back-projected; its height above the table is n.p + d of
   the calibrated table plane (camera frame) when one is given, else the z of the point in
   `table` through the camera pose; x, y in `table` come from the pose.
3. Depth edges: a pixel with a neighbour (3x3) whose depth differs by more than `edge_jump`
   (flying pixels, both sides of an outline) is no candidate; steps 2-3 are one compiled pass.
4. Candidates: min_height < z < max_height, |x|, |y| <= workspace, not an edge; a 3x3 opening
   removes speckle; blobs (outer contours, so filled) under `min_blob_area` (m^2) are dropped.
5. Not the object: a blob within `arm_gap_px` of anything raised that is not a candidate (above
   max_height anywhere, or above min_height outside the workspace), or touching the image border,
   is the arm, the pusher or something out of view, and is dropped. The arm above the object's
   height also stops masks altogether (step 9): the driver parks it out of view.
6. One object: of several blobs the one nearest the last mask's centroid (the largest when there
   is none) is kept, with a warning naming the count; holes inside it are filled.
7. Edges from colour (the depth outline is 1-2 px off: missing and flying pixels, bleeding,
   misregistration): the blob, with the thin candidate parts beside it that the opening took;
   its pixels within `band_px` of the outline, and depth holes and edges within `unknown_px`,
   are decided by colour against two references, the nearest sure object pixel (the blob eroded
   by 2 px) and the nearest sure table pixel (at table height, beyond the band), each averaged
   over its 5x5 sure neighbours. Three models compete (`colour_decision`): a mix of the two,
   object where it covers more than half (so the outline lands within a fraction of a pixel), a
   shade of the table (a cast shadow) and a shade of the object (a face turned from the light).
   Where the references differ by less than `min_contrast`, or the two best models disagree by
   little, the depth decides (raised: object; no reading: the blob).
8. Height: the median of the upper three quarters of the sure object pixels' heights (m): the
   top of a prism, with the lower pixels of sides seen at an angle left out; a high percentile
   would add the noise (p90: +1.3 sigma, 4 mm at 1.25 m).
9. Still scene: no mask while more than `arm_clear_px` pixels in the workspace are above
   max_height (the arm is in view), nor until two consecutive frames agree: at most
   `still_fraction` of the pixels around the object (both frames' masks, dilated) may change
   height by more than `still_change`, or 3 sigma of the depth noise where that is more (sigma
   from the median change of the table pixels around them: 13 mm for the sim's camera at 1.25 m).
Every refusal returns mask None and the reason. Cost: about 7 ms per 640x480 frame on one core
(`push_perception.bench_rgbd`).
"""
from __future__ import annotations

import dataclasses
import math

import cv2
import numpy as np
from numba import njit

from push_perception.contract import PUSH_WORKSPACE

DISTORTION_MODELS = ('plumb_bob', 'rational_polynomial')
_K3 = np.ones((3, 3), np.uint8)
SHADE_RANGE = (0.4, 1.5)        # brightness factors of a surface's shades (shadow .. highlight)
SURE_PX = 2                     # px: the depth outline eroded by this is surely the object
REFERENCE_PX = 12               # px: a colour decision needs object and table pixels this near
TOP_PERCENTILE = 62.5           # the height: the median of the upper 3/4 of the object's pixels


@dataclasses.dataclass(frozen=True)
class SegmentConfig:
    """The segmentation's parameters (metres, pixels)."""

    min_height: float = 0.005          # m above the table: lower is table
    max_height: float = 0.30           # m: higher is not the object (the arm)
    workspace: float = PUSH_WORKSPACE  # m: object pixels have |x|, |y| <= this in `table`
    min_blob_area: float = 2e-4        # m^2: smaller blobs are noise
    edge_jump: float = 0.015           # m: a depth step to a neighbour that marks a discontinuity
    band_px: int = 3                   # px: the colour decides within this distance of the outline
    unknown_px: int = 8                # px: and on depth holes and edges this near (both 0: no colour)
    min_contrast: float = 20.0         # RGB distance of object and table colours under which depth decides
    arm_gap_px: int = 4                # px: a blob this close to raised non-candidates is the arm
    arm_clear_px: int = 30             # px above max_height in the workspace tolerated: else 'arm in view'
    still_change: float = 0.005        # m: the least height change that is motion between two frames
    still_fraction: float = 0.02       # at most this share of the object's region may change

    def check(self) -> None:
        """ValueError naming the first inconsistent value."""
        if not 0.0 <= self.min_height < self.max_height:
            raise ValueError(f'need 0 <= min_height < max_height, got {self.min_height}, {self.max_height}')
        for name in ('workspace', 'min_blob_area', 'edge_jump', 'still_change', 'still_fraction'):
            if not getattr(self, name) > 0:
                raise ValueError(f'{name} must be positive, got {getattr(self, name)}')
        for name in ('band_px', 'unknown_px', 'arm_gap_px', 'arm_clear_px'):
            if getattr(self, name) < 0:
                raise ValueError(f'{name} must be >= 0, got {getattr(self, name)}')


@dataclasses.dataclass
class RgbdMask:
    """One frame's outcome: the 0/255 mask (None when refused, with the reason), the object's
    height (m, NaN without a mask), the blob count before choosing one, warnings."""

    mask: np.ndarray | None
    reason: str = ''
    height: float = math.nan
    n_blobs: int = 0
    warnings: list = dataclasses.field(default_factory=list)


def depth_to_metres(depth: np.ndarray, encoding: str) -> np.ndarray:
    """A depth image per REP 118 as float32 metres with NaN for no reading: '16UC1' / 'mono16'
    millimetres with 0 = none, '32FC1' metres with NaN (or 0, +-inf) = none; ValueError otherwise."""
    depth = np.asarray(depth)
    if encoding in ('16UC1', 'mono16'):
        if depth.dtype != np.uint16:
            raise ValueError(f'{encoding} depth must be uint16, got {depth.dtype}')
        out = depth.astype(np.float32) * np.float32(1e-3)
        out[depth == 0] = np.nan
        return out
    if encoding == '32FC1':
        if depth.dtype != np.float32:
            raise ValueError(f'32FC1 depth must be float32, got {depth.dtype}')
        out = depth.copy()
        out[~(np.isfinite(out) & (out > 0))] = np.nan
        return out
    raise ValueError(f"depth encoding must be 16UC1 (mm) or 32FC1 (m), got '{encoding}'")


@njit(cache=True)
def _height_pass(depth, sz, sx, sy, oz, ox, oy, ws, lo, hi, jump):
    """One pass over the pixels: heights z (NaN: no reading), edge (a neighbour's depth differs
    by more than `jump`), candidate (lo < z < hi in the workspace, not an edge), other (z > lo
    but not a candidate's range or place), the count above hi in the workspace, and the count
    of readings."""
    h, w = depth.shape
    z = np.empty((h, w), np.float32)
    edge = np.zeros((h, w), np.uint8)
    cand = np.zeros((h, w), np.uint8)
    other = np.zeros((h, w), np.uint8)
    above = 0
    readings = 0
    for v in range(h):
        for u in range(w):
            d = depth[v, u]
            if not d > 0:
                z[v, u] = np.nan
                continue
            readings += 1
            zz = d * sz[v, u] + oz
            z[v, u] = zz
            is_edge = False
            for dv in range(-1, 2):
                vv = v + dv
                if vv < 0 or vv >= h:
                    continue
                for du in range(-1, 2):
                    uu = u + du
                    if uu < 0 or uu >= w:
                        continue
                    dn = depth[vv, uu]
                    if dn > 0 and abs(dn - d) > jump:
                        is_edge = True
            inside = abs(d * sx[v, u] + ox) <= ws and abs(d * sy[v, u] + oy) <= ws
            if is_edge:
                edge[v, u] = 1
            if inside and zz >= hi:
                above += 1
            if zz > lo:
                if inside and zz < hi:
                    if not is_edge:
                        cand[v, u] = 1
                else:
                    other[v, u] = 1
    return z, edge, cand, other, above, readings


def _disk(radius: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))


def shade_distance(color: np.ndarray, mean: np.ndarray, lo: float = SHADE_RANGE[0],
                   hi: float = SHADE_RANGE[1]) -> np.ndarray:
    """Squared RGB distance (..., 3) -> (...) of each colour to its mean's shades k * mean,
    lo <= k <= hi: a shadow or a turned face changes a surface's brightness, not its hue."""
    k = np.sum(color * mean, axis=-1) / np.maximum(np.sum(mean * mean, axis=-1), 1.0)
    k = np.clip(k, lo, hi)[..., None]
    return np.sum((color - k * mean) ** 2, axis=-1)


def colour_decision(color: np.ndarray, fg: np.ndarray, bg: np.ndarray, min_contrast: float):
    """Per pixel (N, 3) with its object and table colours (N, 3): (object?, decided?) by the
    model that explains the colour best: a mix a fg + (1 - a) bg (object if a > 1/2), a shade of
    bg (a cast shadow: table) or a shade of fg (a face turned from the light: object). Undecided
    where fg and bg differ by less than `min_contrast`, or where the two best models disagree
    with residuals within `min_contrast / 2`."""
    span = fg - bg
    span2 = np.sum(span * span, axis=1)
    a = np.clip(np.sum((color - bg) * span, axis=1) / np.maximum(span2, 1.0), 0.0, 1.0)
    residuals = np.stack([np.sum((color - bg - a[:, None] * span) ** 2, axis=1),
                          shade_distance(color, bg), shade_distance(color, fg)], axis=1)
    says = np.stack([a > 0.5, np.zeros(len(a), bool), np.ones(len(a), bool)], axis=1)
    order = np.argsort(residuals, axis=1)
    rows = np.arange(len(a))
    best, second = order[:, 0], order[:, 1]
    verdict = says[rows, best]
    clear = (says[rows, second] == verdict) | \
        (residuals[rows, second] - residuals[rows, best] >= (min_contrast / 2) ** 2)
    return verdict, clear & (span2 >= min_contrast ** 2)


def _nearest_colour(color: np.ndarray, sure: np.ndarray, at: np.ndarray):
    """For the flat pixel indices `at`: (N, 3) colours of the nearest `sure` pixel, averaged over
    the sure pixels of its 5x5 neighbourhood, and (N,) distances to it (px; inf if none)."""
    if not sure.any():
        return np.zeros((len(at), 3), np.float32), np.full(len(at), np.inf, np.float32)
    weight = sure.astype(np.float32)
    count = cv2.boxFilter(weight, -1, (5, 5), normalize=False)
    total = cv2.boxFilter(color * weight[..., None], -1, (5, 5), normalize=False)
    on = sure.reshape(-1) > 0
    mean = total.reshape(-1, 3)[on] / count.reshape(-1)[on, None]
    dist, labels = cv2.distanceTransformWithLabels((sure == 0).view(np.uint8), cv2.DIST_L2, 5,
                                                   labelType=cv2.DIST_LABEL_PIXEL)
    return mean[labels.reshape(-1)[at] - 1], dist.reshape(-1)[at]   # labels: 1-based, raster order


def fill_holes(mask: np.ndarray) -> np.ndarray:
    """A uint8 0/1 mask with every region that the border cannot reach set to 1."""
    padded = np.pad(mask, 1)
    flood = padded.copy()
    cv2.floodFill(flood, np.zeros((flood.shape[0] + 2, flood.shape[1] + 2), np.uint8), (0, 0), 1)
    return (padded | (1 - flood))[1:-1, 1:-1]


class RgbdSegmenter:
    """Masks from consecutive frames of one calibrated camera: `set_camera`, `set_pose`, then
    `segment` per frame (it keeps the last frame for the still-scene check and the last mask's
    centroid for choosing among blobs)."""

    def __init__(self, config: SegmentConfig = SegmentConfig()):
        config.check()
        self.config = config
        self._intrinsics = None     # (K, width, height, undistortion maps or None)
        self._pose = None           # (4x4 pose, plane (n, d) or None)
        self._rays = None           # per-pixel float32 images: height slope, x slope, y slope
        self.reset()

    def reset(self) -> None:
        """Forget the last frame and the last mask (a new scene)."""
        self._previous = None
        self._centroid = None

    @property
    def ready(self) -> str:
        """'' once a camera and a pose are set, else what is missing."""
        missing = [n for n, v in (('camera intrinsics', self._intrinsics), ('camera pose', self._pose))
                   if v is None]
        return ' and '.join(missing)

    @property
    def camera_matrix(self) -> np.ndarray | None:
        """K of the pinhole model the masks are in (the input's, with no distortion)."""
        return None if self._intrinsics is None else self._intrinsics[0]

    def set_camera(self, K, width: int, height: int, D=(), distortion_model: str = 'plumb_bob') -> None:
        """The colour camera's intrinsics; ValueError with the reason when they are unusable."""
        K = np.asarray(K, dtype=float).reshape(3, 3)
        if not np.all(np.isfinite(K)) or K[0, 0] <= 0 or K[1, 1] <= 0 or abs(K[2, 2] - 1) > 1e-9:
            raise ValueError(f'camera K is not a pinhole matrix: {K.flatten().tolist()}')
        if int(width) <= 0 or int(height) <= 0:
            raise ValueError(f'camera size must be positive, got {width}x{height}')
        D = np.asarray(D, dtype=float).ravel()
        maps = None
        if D.size and np.any(D != 0):
            if distortion_model not in DISTORTION_MODELS or D.size not in (4, 5, 8, 12, 14):
                raise ValueError(f"distortion model '{distortion_model}' with {D.size} coefficients is "
                                 f"not supported (only {', '.join(DISTORTION_MODELS)})")
            maps = cv2.initUndistortRectifyMap(K, D, None, K, (int(width), int(height)), cv2.CV_16SC2)
        old, self._intrinsics = self._intrinsics, (K, int(width), int(height), maps)
        if old is None or not np.array_equal(K, old[0]) or old[1:3] != self._intrinsics[1:3]:
            self._rebuild()

    def set_pose(self, pose, table_plane=None) -> None:
        """The 4x4 pose of the camera in `table` and optionally the table plane (normal, offset) in
        the camera frame; ValueError when the camera does not look down at the table."""
        T = np.asarray(pose, dtype=float)
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise ValueError(f'camera pose must be a finite 4x4 transform, got shape {T.shape}')
        R = T[:3, :3]
        if not np.allclose(R.T @ R, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
            raise ValueError('camera pose rotation is not a rotation matrix')
        if T[2, 3] <= self.config.min_height or R[2, 2] >= 0:
            raise ValueError(f'camera at {T[:3, 3].round(3).tolist()} does not look down at the table')
        plane = None
        if table_plane is not None:
            n, d = np.asarray(table_plane[0], dtype=float).reshape(3), float(table_plane[1])
            if not (np.all(np.isfinite(n)) and math.isfinite(d)) or np.linalg.norm(n) < 1e-9:
                raise ValueError(f'table plane {n.tolist()}, {d} is not a plane')
            n /= np.linalg.norm(n)
            if d < 0:                 # the camera is on the positive side: heights are n.p + d
                n, d = -n, -d
            plane = (n, d)
        self._pose = (T, plane)
        self._rebuild()

    def _rebuild(self) -> None:
        self._rays = None
        self.reset()
        if self._intrinsics is None or self._pose is None:
            return
        K, w, h, _ = self._intrinsics
        (T, plane) = self._pose
        v, u = np.mgrid[0:h, 0:w].astype(np.float64)
        rays = np.stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones_like(u)], axis=-1)
        in_table = rays @ T[:3, :3].T
        slope_z = rays @ plane[0] if plane is not None else in_table[..., 2]
        self._rays = tuple(np.ascontiguousarray(a, dtype=np.float32)
                           for a in (slope_z, in_table[..., 0], in_table[..., 1]))
        self._offsets = (np.float32(plane[1] if plane is not None else T[2, 3]),
                         np.float32(T[0, 3]), np.float32(T[1, 3]))
        meets_table = slope_z < 0           # farthest depth at which a pixel can see the table
        self._farthest = float(np.max(-self._offsets[0] / slope_z[meets_table])) \
            if meets_table.all() else math.inf

    def segment(self, color: np.ndarray, depth: np.ndarray) -> RgbdMask:
        """The mask of one frame: colour (H, W, 3) uint8 RGB, depth (H, W) float metres with NaN
        for no reading (`depth_to_metres`), aligned to the colour."""
        problem = self._check_inputs(color, depth)
        if problem:
            return RgbdMask(None, problem)
        maps = self._intrinsics[3]
        depth = depth.astype(np.float32, copy=False)
        if maps is not None:
            color = cv2.remap(color, *maps, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            depth = cv2.remap(depth, *maps, cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT,
                              borderValue=float('nan'))
        frame = self._frame(depth)
        if frame is None:
            self._previous = None
            return RgbdMask(None, 'depth image has no readings (all zero or NaN)')
        z, edge, cand, other, above_px = frame
        edge = edge.view(bool)
        result, centroid, blob = self._object(color, depth, z, edge, cand, other)
        previous, self._previous = self._previous, (np.where(edge, np.float32(np.nan), z), blob)
        if above_px > self.config.arm_clear_px:
            return self._refuse(result, f'arm in view: {above_px} px above max_height '
                                        f'{self.config.max_height:.2f} m in the workspace')
        if result.mask is None:
            return result
        if previous is None:
            return self._refuse(result, 'waiting for a second frame to check that the scene is still')
        moved = self._moved(previous, self._previous)
        if moved:
            return self._refuse(result, moved)
        self._centroid = centroid
        return result

    @staticmethod
    def _refuse(result: RgbdMask, reason: str) -> RgbdMask:
        return RgbdMask(None, reason, result.height, result.n_blobs, result.warnings)

    def _check_inputs(self, color, depth) -> str:
        if self.ready:
            return f'no {self.ready} yet'
        _, w, h, _ = self._intrinsics
        color, depth = np.asarray(color), np.asarray(depth)
        if color.ndim != 3 or color.shape[2] != 3 or color.dtype != np.uint8:
            return f'colour image must be (h, w, 3) uint8, got {color.shape} {color.dtype}'
        if depth.ndim != 2 or depth.dtype.kind != 'f':
            return f'depth image must be (h, w) float metres, got {depth.shape} {depth.dtype}'
        if color.shape[:2] != (h, w) or depth.shape != (h, w):
            return (f'image sizes disagree: colour {color.shape[1]}x{color.shape[0]}, depth '
                    f'{depth.shape[1]}x{depth.shape[0]}, camera info {w}x{h}')
        return ''

    def _frame(self, depth: np.ndarray):
        """(heights with NaN where no reading, edge, candidate and other-raised 0/1 masks, px
        above max_height in the workspace), or None for an image without readings."""
        cfg = self.config
        sz, sx, sy = self._rays
        oz, ox, oy = self._offsets
        out = _height_pass(depth, sz, sx, sy, oz, ox, oy, *(np.float32(v) for v in (
            cfg.workspace, cfg.min_height, cfg.max_height, cfg.edge_jump)))
        return None if out[5] == 0 else out[:5]

    def _blobs(self, depth, cand, other):
        """(blobs as (x0, y0, filled 0/1 crop, centroid (u, v), px), count dropped as the arm or
        out of view) of the candidates (0/1 image)."""
        cfg = self.config
        K, w, h, _ = self._intrinsics
        cand = cv2.morphologyEx(cand, cv2.MORPH_OPEN, _K3)
        contours, _ = cv2.findContours(cand, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        gap = cfg.arm_gap_px
        pixel_area = 1.0 / (K[0, 0] * K[1, 1])              # m^2 per px at 1 m
        blobs, dropped = [], 0
        for contour in contours:
            x0, y0, bw, bh = cv2.boundingRect(contour)
            at_most = (cv2.contourArea(contour) + len(contour)) * pixel_area * self._farthest ** 2
            if at_most < cfg.min_blob_area:           # too small even at the farthest table depth
                continue
            crop = np.zeros((bh + 2 * gap, bw + 2 * gap), np.uint8)
            cv2.drawContours(crop, [contour], 0, 1, -1, offset=(gap - x0, gap - y0))
            inner = crop[gap:gap + bh, gap:gap + bw]
            on = inner > 0
            area = int(np.count_nonzero(on))
            d = float(np.nanmedian(depth[y0:y0 + bh, x0:x0 + bw][on]))
            if not area * pixel_area * d * d >= cfg.min_blob_area:
                continue
            if x0 == 0 or y0 == 0 or x0 + bw == w or y0 + bh == h:
                dropped += 1
                continue
            ex0, ey0 = x0 - gap, y0 - gap
            ring = cv2.dilate(crop, _disk(gap)) if gap else crop
            cx0, cy0 = max(ex0, 0), max(ey0, 0)
            cx1, cy1 = min(ex0 + ring.shape[1], w), min(ey0 + ring.shape[0], h)
            if np.any(other[cy0:cy1, cx0:cx1] & ring[cy0 - ey0:cy1 - ey0, cx0 - ex0:cx1 - ex0]):
                dropped += 1
                continue
            m = cv2.moments(inner, binaryImage=True)
            blobs.append((x0, y0, inner.copy(), (x0 + m['m10'] / m['m00'], y0 + m['m01'] / m['m00']), area))
        return blobs, dropped

    def _object(self, color, depth, z, edge, cand, other):
        """(RgbdMask with the mask or the reason, the mask's centroid (u, v), the depth blob as
        (x0, y0, 0/1 crop) or None)."""
        cfg = self.config
        blobs, dropped = self._blobs(depth, cand, other)
        if not blobs:
            why = (f'no object on the table: no blob of at least {cfg.min_blob_area * 1e4:.1f} cm^2 '
                   f'between {cfg.min_height * 1e3:.0f} mm and {cfg.max_height:.2f} m in the workspace')
            if dropped:
                why += f' ({dropped} dropped: touching the arm, the workspace edge or the image border)'
            return RgbdMask(None, why), None, None
        warnings = []
        best = blobs[0]
        if len(blobs) > 1:
            if self._centroid is not None:
                best = min(blobs, key=lambda b: math.dist(b[3], self._centroid))
                how = "the one nearest the last mask's centroid"
            else:
                best = max(blobs, key=lambda b: b[4])
                how = 'the largest (no last mask yet)'
            warnings.append(f'{len(blobs)} blobs above the table: kept {how} at pixel '
                            f'({best[3][0]:.0f}, {best[3][1]:.0f})')
        blob = best[:3]
        refined, heights = self._refine(color, z, edge, cand, blob)
        if refined is None:
            return (RgbdMask(None, 'object mask lost in the colour refinement', n_blobs=len(blobs),
                             warnings=warnings), None, blob)
        rx, ry, crop = refined
        m = cv2.moments(crop, binaryImage=True)
        mask = np.zeros(z.shape, np.uint8)
        mask[ry:ry + crop.shape[0], rx:rx + crop.shape[1]] = crop * np.uint8(255)
        height = float(np.percentile(heights, TOP_PERCENTILE)) if heights.size else math.nan
        return (RgbdMask(mask, '', height, len(blobs), warnings),
                (rx + m['m10'] / m['m00'], ry + m['m01'] / m['m00']), blob)

    def _refine(self, color, z, edge, cand, blob):
        """The blob (with the thin candidate parts next to it that the opening took, holes filled)
        and its outline moved to the colour edge within the band: ((x0, y0, 0/1 crop) or None,
        heights of the sure object pixels)."""
        cfg = self.config
        h, w = z.shape
        r_out = cfg.band_px
        r_far = max(r_out, cfg.unknown_px)
        pad = r_far + REFERENCE_PX + 2
        bx, by, crop = blob
        x0, y0 = max(bx - pad, 0), max(by - pad, 0)
        x1, y1 = min(bx + crop.shape[1] + pad, w), min(by + crop.shape[0] + pad, h)
        obj = np.zeros((y1 - y0, x1 - x0), np.uint8)
        obj[by - y0:by - y0 + crop.shape[0], bx - x0:bx - x0 + crop.shape[1]] = crop
        obj = fill_holes(obj | (cand[y0:y1, x0:x1] & cv2.dilate(obj, _disk(2))))
        zc, ec = z[y0:y1, x0:x1], edge[y0:y1, x0:x1]
        sure_fg = cv2.erode(obj, _disk(SURE_PX))
        heights = zc[(sure_fg > 0) & ~ec & np.isfinite(zc)]
        if r_far == 0:                                  # no band: the depth outline alone
            return (x0, y0, obj), heights
        unknown = ec | np.isnan(zc)
        grown = (cv2.dilate(obj, _disk(r_out)) > 0) | (unknown & (cv2.dilate(obj, _disk(r_far)) > 0))
        sure_bg = ((zc < np.float32(cfg.min_height)) & ~ec & ~grown).view(np.uint8)
        band = np.flatnonzero(grown & (sure_fg == 0))
        c = color[y0:y1, x0:x1].astype(np.float32)
        fg, fg_dist = _nearest_colour(c, sure_fg, band)
        bg, bg_dist = _nearest_colour(c, sure_bg, band)
        by_colour, sure = colour_decision(c.reshape(-1, 3)[band], fg, bg, cfg.min_contrast)
        sure &= (fg_dist <= REFERENCE_PX) & (bg_dist <= REFERENCE_PX)
        zb = zc.reshape(-1)[band]                      # else the depth: raised, or the blob where no reading
        by_depth = np.where(np.isnan(zb), obj.reshape(-1)[band] > 0, zb > np.float32(cfg.min_height))
        refined = sure_fg.copy()
        refined.reshape(-1)[band] = np.where(sure, by_colour, by_depth)
        n, labels, stats, _ = cv2.connectedComponentsWithStats(refined, connectivity=8)
        if n < 2:
            return None, heights
        best = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
        return (x0, y0, fill_holes((labels == best).view(np.uint8))), heights

    def _moved(self, previous, current) -> str:
        """The reason the scene is not still since the previous frame, or ''."""
        cfg = self.config
        (z_prev, blob_prev), (z, blob) = previous, current
        if z_prev.shape != z.shape:
            return 'waiting for a second frame to check that the scene is still'
        blobs = [b for b in (blob_prev, blob) if b is not None]
        x0 = max(min(b[0] for b in blobs) - 9, 0)
        y0 = max(min(b[1] for b in blobs) - 9, 0)
        x1 = min(max(b[0] + b[2].shape[1] for b in blobs) + 9, z.shape[1])
        y1 = min(max(b[1] + b[2].shape[0] for b in blobs) + 9, z.shape[0])
        region = np.zeros((y1 - y0, x1 - x0), np.uint8)
        for bx, by, crop in blobs:
            region[by - y0:by - y0 + crop.shape[0], bx - x0:bx - x0 + crop.shape[1]] |= crop
        near = cv2.dilate(region, _disk(4)) > 0
        ring = (cv2.dilate(region, _disk(8)) > 0) & ~near  # the table around both frames' objects
        dz = np.abs(z[y0:y1, x0:x1] - z_prev[y0:y1, x0:x1])   # NaN where either has no reading
        change, table = dz[near], dz[ring]
        change, table = change[np.isfinite(change)], table[np.isfinite(table)]
        n, total = change.size, int(np.count_nonzero(near))
        if n < 0.5 * total:
            return (f'scene not still: only {n} of {total} px around the object have depth in both '
                    'frames')
        noise = 1.4826 * float(np.median(table)) if table.size >= 20 else 0.0   # MAD of the table
        threshold = max(cfg.still_change, 3.0 * noise)
        changed = int(np.count_nonzero(change > np.float32(threshold)))
        if changed > cfg.still_fraction * n:
            return (f'scene not still: {100.0 * changed / n:.1f} % of the object region changed height '
                    f'by more than {threshold * 1e3:.0f} mm since the last frame')
        return ''
