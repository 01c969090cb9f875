"""The object's orientation through an episode: its rotational symmetry and its tracked yaw.

`symmetry_order` reads the symmetry of the shape off the first mask's contour: the contour
rotated about the VCOM by 360/k deg overlaps itself (IoU of the two polygons, rasterised at 1 mm)
by at least the threshold for every multiple of 360/k: order k (1 = no symmetry), or at every
angle: continuous (0). The contour is smoothed sub-pixel, so rotating it does not alias as
rotating the pixels would. Seen from a camera above, a prism's silhouette on the table plane is
its top and bottom faces merged: stretched away from the point below the camera by up to
rho * h / (H - h) (rho: distance from that point, h: the object's height, H: the camera's), so an
off-centre disc looks like a short stadium. `parallax_corrected` compresses the contour along that
radial direction by its excess extent over the tangential one, up to what an object of
MAX_OBJECT_HEIGHT could cause, before the test. `YawTracker` registers each mask against the
episode's first mask within a window around the previous yaw (one push turns an object by a
bounded amount), so a near-symmetric match far from it is never taken, and the estimate does not
drift as a chain of push-to-push registrations would. A push that turns the object past the
window (a hook spun by 120 deg) leaves no good match in it; the tracker then searches every
angle. Errors to a goal yaw are taken modulo the symmetry; a continuous shape has none.

One mask cannot tell a symmetric shape from one that nearly is (an outline a few pixels off being
symmetric overlaps its turned self as well as a true square does seen off-centre), but every mask
of the episode can: registered at the tracked yaw, a mask of a truly symmetric object overlaps the
first mask as well there as at the symmetric turns (yaw + 360 j / k), a near-symmetric one better
at the tracked yaw, push after push. `YawTracker` keeps the mean of that overlap gap per symmetric
turn over the masks after the first, and when the gap at a turn is above zero by
SYMMETRY_EVIDENCE_Z standard errors (the per-mask spread taken as SYMMETRY_GAP_STD), that turn is
refuted, and the order is the largest divisor of the first mask's whose turns are all unrefuted
(1: none): the goal's yaw is no longer taken modulo a symmetry the shape does not have. The means
are recomputed at every mask, so a turn refuted early by a few unlucky masks is restored when
later ones bring its mean back down.
"""
from __future__ import annotations

import math

import numpy as np

import cv2

from push_perception.geometry import CameraModel, MaskState, register_near
from push_perception.transforms import wrap_angle

CONTINUOUS = 0
SYMMETRY_IOU = 0.935           # order k: every turn by 360/k deg overlaps this well. Training and own
                               # shapes: symmetric 0.88-1.0 (3 mm pixels, perspective off-centre),
                               # near-symmetric ones (a 9/8 cm trapezoid, a notched bar) 0.88-0.93:
                               # high, so that no asymmetric shape is taken as symmetric
CONTINUOUS_IOU = 0.915         # continuous: every turn overlaps this well (discs 0.92-0.96, a 4 x 3.6
                               # cm ellipse 0.88, a hexagon 0.86)
MAX_ORDER = 8
MAX_OBJECT_HEIGHT = 0.05       # m: the tallest object the parallax correction allows for
TRACK_WINDOW_DEG = 45.0        # one push turns the object by less than this beyond its predicted turn
LOST_OVERLAP = 0.8             # a best match in the window below this: the push turned the object past
                               # the window (validation shapes: right matches 0.85-1.0)
SHAPE_LOST_OVERLAP = 0.75      # a best match at any turn below this: the outline is no longer that of
                               # the first mask (tipped over, lifted, another object)
SYMMETRY_GAP_STD = 0.02        # per-mask spread of the overlap gap of a truly symmetric shape: up to
                               # 0.021 on the training and validation ones (bench_symmetry_gap)
SYMMETRY_EVIDENCE_Z = 3.0      # standard errors above zero at which a mean gap refutes a symmetric turn
SYMMETRY_WINDOW_DEG = 4.0      # the symmetric turn's match is searched this far around yaw + 360 j / k


def polygon_centroid(poly: np.ndarray) -> np.ndarray:
    """The area centroid of a simple polygon (N,2)."""
    x, y = poly[:, 0], poly[:, 1]
    cross = x * np.roll(y, -1) - np.roll(x, -1) * y
    area = cross.sum() / 2.0
    return np.array([((x + np.roll(x, -1)) * cross).sum(), ((y + np.roll(y, -1)) * cross).sum()]) / (6.0 * area)


def contour_overlaps(contour: np.ndarray, angles, cell: float = 0.001) -> np.ndarray:
    """IoU of the polygon `contour` with itself rotated by each angle (rad) about its centroid."""
    contour = np.asarray(contour, float)
    rel = contour - polygon_centroid(contour)
    half = float(np.abs(rel).max()) * 1.5 + 2 * cell
    size = int(np.ceil(2 * half / cell))

    def raster(points):
        img = np.zeros((size, size), np.uint8)
        px = np.round((points + half) / cell * 16).astype(np.int32)
        cv2.fillPoly(img, [px], 1, cv2.LINE_8, shift=4)
        return img.astype(bool)

    base = raster(rel)
    out = []
    for a in np.atleast_1d(angles):
        c, s = math.cos(a), math.sin(a)
        rot = raster(rel @ np.array([[c, s], [-s, c]]))
        out.append(np.count_nonzero(base & rot) / max(np.count_nonzero(base | rot), 1))
    return np.array(out)


def parallax_corrected(contour: np.ndarray, camera: CameraModel,
                       max_height: float = MAX_OBJECT_HEIGHT) -> np.ndarray:
    """The contour (N,2, on the table plane) compressed along the direction away from the point
    below the camera by its extent beyond the perpendicular one, at most the stretch that an object
    `max_height` tall shows there."""
    contour = np.asarray(contour, float)
    centre = polygon_centroid(contour)
    away = centre - camera.position[:2]
    rho = float(np.linalg.norm(away))
    if rho < 1e-3:
        return contour
    u = away / rho
    rel = contour - centre
    along, across = rel @ u, rel @ np.array([-u[1], u[0]])
    extent = float(along.max() - along.min())
    stretch = min(max(extent - float(across.max() - across.min()), 0.0),
                  rho * max_height / (camera.position[2] - max_height))
    return contour - np.outer(along * stretch / extent, u)


def symmetry_order(state: MaskState, camera: CameraModel | None = None,
                   threshold: float = SYMMETRY_IOU, continuous_threshold: float = CONTINUOUS_IOU,
                   max_order: int = MAX_ORDER) -> int:
    """CONTINUOUS (0) or the largest order k <= max_order of the shape's rotational symmetry (1: none);
    with the camera, on the parallax-corrected contour."""
    contour = state.contour if camera is None else parallax_corrected(state.contour, camera)
    ious = contour_overlaps(contour, np.deg2rad(np.arange(5.0, 360.0, 5.0)))
    if ious.min() >= continuous_threshold:
        return CONTINUOUS
    for k in range(max_order, 1, -1):
        turns = np.deg2rad(360.0 * np.arange(1, k) / k)
        if contour_overlaps(contour, turns).min() >= threshold:
            return k
    return 1


def symmetric_error(error, order: int):
    """A yaw error (rad) reduced modulo the symmetry: the smallest equivalent turn (0 if continuous).
    A float for a scalar, an array (elementwise the same) for an array."""
    if np.ndim(error):
        if order == CONTINUOUS:
            return np.zeros(np.shape(error))
        period = 2.0 * math.pi / order
        return (np.asarray(error, float) + period / 2.0) % period - period / 2.0
    if order == CONTINUOUS:
        return 0.0
    period = 2.0 * math.pi / order
    return float((error + period / 2.0) % period - period / 2.0)


class YawTracker:
    """The yaw of the object relative to the first mask of the episode (rad, unwrapped)."""

    def __init__(self, camera: CameraModel, first_mask: np.ndarray, order: int,
                 window_deg: float = TRACK_WINDOW_DEG):
        self.camera, self.reference, self.order = camera, first_mask, order
        self.detected_order = order      # the first mask's reading; `order` may fall below it
        self.window_deg = window_deg
        self.yaw = 0.0
        self.overlap = 1.0
        self._updates = 0
        self._gap_sum = np.zeros(max(order - 1, 0))   # per symmetric turn j = 1 .. order-1
        self._gaps = 0

    def update(self, mask: np.ndarray, expected_turn: float = 0.0) -> float:
        """Registers `mask` near the previous yaw plus the turn the last push was expected to make
        (rad, e.g. the FDE's prediction); returns the new yaw."""
        if self.order == CONTINUOUS:
            return self.yaw
        expected = wrap_angle(self.yaw + expected_turn)
        found, self.overlap = register_near(self.reference, mask, self.camera, expected, self.window_deg)
        if self.overlap < LOST_OVERLAP:     # lost: search the whole turn, keep it if it fits better
            anywhere, overlap = register_near(self.reference, mask, self.camera, expected, 180.0)
            if overlap > self.overlap:
                found, self.overlap = anywhere, overlap
        self.yaw += float(wrap_angle(found - self.yaw))
        self._updates += 1
        if self.detected_order > 1 and self._updates > 1 and self.overlap >= LOST_OVERLAP:
            self._weigh_symmetry(mask, found)
        return self.yaw

    def _weigh_symmetry(self, mask: np.ndarray, found: float) -> None:
        """Adds this mask's overlap gap at each of the detected order's symmetric turns and sets
        `order` to the largest divisor of it whose turns the mean gaps do not refute."""
        n = self.detected_order
        for j in range(1, n):
            turn = found + 2.0 * math.pi * j / n
            self._gap_sum[j - 1] += self.overlap - register_near(self.reference, mask, self.camera, turn,
                                                                  SYMMETRY_WINDOW_DEG)[1]
        self._gaps += 1
        refuted = (self._gap_sum / self._gaps * math.sqrt(self._gaps) / SYMMETRY_GAP_STD
                   > SYMMETRY_EVIDENCE_Z)
        self.order = next(m for m in range(n, 0, -1)
                          if n % m == 0 and not refuted[[j - 1 for j in range(n // m, n, n // m)]].any())

    def error_to(self, goal_yaw: float) -> float:
        """Signed turn (rad) still needed to reach goal_yaw (relative to the first mask), modulo symmetry."""
        return symmetric_error(float(wrap_angle(goal_yaw - self.yaw)), self.order)
