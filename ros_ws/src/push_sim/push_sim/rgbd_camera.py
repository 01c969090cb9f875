"""A RealSense-D435-like RGB-D camera over the table, rendered with PyBullet's CPU renderer (ROS-free).

Camera: 640 x 480 colour, fx = fy = 615 px, (cx, cy) = (321.7, 242.3), no distortion; depth is
aligned to the colour pixels (as realsense2_camera's aligned_depth_to_color). Nominal pose: 1.25 m
above the table origin, looking straight down, oriented as the sim's mask camera (camera_optical
x = table +x, y = table -y, z = table -z). At 1.25 m the view covers 1.30 m x 0.98 m of the
table (x within +-0.65 m, y within +-0.49 m); `camera_pose(seed)` perturbs it by a turn of up
to 2 deg about the vertical, a tilt of 2-4 deg off vertical about a random horizontal axis and an
offset of 1-3 cm in a random direction (every seed >= 0, seed 0 included; a negative seed
gives the nominal pose). With any such pose everything within 9 cm of the object workspace
|x|, |y| <= 0.25 m (along the axes out to 0.34 m), from the table up to 5 cm, is in view: an
object anywhere in the workspace is seen whole. The parked UR10's shoulder shows at the left edge
(x < -0.55 m) from some poses.

Pixels: pixel (u, v) (column, row) sees the ray K^-1 [u, v, 1], the centre of the top-left pixel
being (0, 0). TinyRenderer samples each triangle at integer screen coordinates (not at the pixel
centres + 0.5 of OpenGL) and PyBullet flips its rows, so an OpenGL projection built from K with
pixel-centre conventions (camera.py's) shifts the image by half a pixel in both axes (+0.5 px in
u, -0.5 px in v); `tiny_projection_matrix` removes that shift. Measured on the centroids of flat
10 cm squares (bench_rgbd): 0.81 px largest offset before, 0.09 px after (their sampling noise).

Rendering: the table top and the board (when shown) are drawn analytically, the table as its
colour and exact plane depth, the board as its texture area-averaged to about a pixel and warped
through the plane's homography (anti-aliased: its corners are found within 0.1 px). TinyRenderer
draws only the bodies above them, in the smallest window around their links in view; links out
of view are made transparent meanwhile (the renderer skips those). A frame takes 2-3 ms in the
fast world and 20-25 ms with the arm's shoulder in view, against 75 / 125 ms for one full-image
TinyRenderer pass over a visible table. No shadows; a directional light from above with ambient
light shades the object's faces apart.

Depth: the true depth along the optical axis (camera z, not the ray length) from the z-buffer.
`DepthNoise` turns it into what a D435 gives: Gaussian noise sigma(z) = 0.8 mm + 1.5e-3 z^2
(3.1 mm at 1.25 m), 1 mm steps (16UC1 millimetres), no reading (0) on half the pixels next to a
depth step over 1 cm, 0.2 % random dropouts, and none nearer than 0.28 m (the D435's minimum).
`ColourNoise` does the same for the colour image: a Gaussian blur of 0.7 px (the optics) and read
noise of 3 levels (8-bit) per channel.
"""
from __future__ import annotations

import dataclasses

import cv2
import numpy as np
import pybullet as pb

from push_sim.camera import Camera
from push_sim.charuco_board import LIFT
from push_sim.scene_view import OBJECT_RGBA

WIDTH, HEIGHT = 640, 480
FX = FY = 615.0
CX, CY = 321.7, 242.3
CAMERA_HEIGHT = 1.25                # m above the table top, nominal
NOMINAL_QUATERNION = (1.0, 0.0, 0.0, 0.0)   # camera_optical in table: x = +x, y = -y, z = -z
TILT_DEG = (2.0, 4.0)               # range of the perturbation's angle off vertical
YAW_DEG = 2.0                       # and of its turn about the vertical: +-YAW_DEG
OFFSET_M = (0.01, 0.03)             # range of the perturbation's offset length
NEAR, FAR = 0.1, 3.0                # m: the renderer's clipping planes
TABLE_RGB = (158, 134, 108)         # the table top as the camera sees it (lit)
BOARD_BLACK, BOARD_WHITE = 22.0, 232.0   # the board's printed black and white, lit
AABB_MARGIN = 0.02                  # m around a link's collision box when finding it in view
LIGHT_DIRECTION = (0.4, -0.3, 1.0)  # towards the light, in table
LIGHT = {'lightAmbientCoeff': 0.55, 'lightDiffuseCoeff': 0.5, 'lightSpecularCoeff': 0.0}
COLOUR_FRAME = 'camera_color_optical_frame'


def camera_pose(seed: int) -> tuple[tuple, tuple]:
    """(position, quaternion xyzw) of camera_optical in table for `seed`: the nominal pose turned
    by YAW_DEG about the vertical, then tilted by TILT_DEG about a random horizontal axis (both
    through the optical centre), and moved by OFFSET_M in a random direction; the nominal pose
    for a negative seed. Deterministic per seed."""
    position = np.array([0.0, 0.0, CAMERA_HEIGHT])
    if seed < 0:
        return tuple(position), NOMINAL_QUATERNION
    rng = np.random.default_rng(seed)
    heading, tilt = rng.uniform(0.0, 2 * np.pi), np.deg2rad(rng.uniform(*TILT_DEG))
    yaw = np.deg2rad(rng.uniform(-YAW_DEG, YAW_DEG))
    turn_tilt = np.array([np.cos(heading) * np.sin(tilt / 2), np.sin(heading) * np.sin(tilt / 2),
                          0.0, np.cos(tilt / 2)])
    turn_yaw = np.array([0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2)])
    quaternion = _unit(_multiply(turn_tilt, _multiply(turn_yaw, np.asarray(NOMINAL_QUATERNION))))
    position = position + _unit(rng.normal(size=3)) * rng.uniform(*OFFSET_M)
    return tuple(float(p) for p in position), tuple(float(q) for q in quaternion)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a b of quaternions (x, y, z, w): b's rotation, then a's."""
    (ax, ay, az, aw), (bx, by, bz, bw) = a, b
    return np.array([aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz])


def intrinsics() -> np.ndarray:
    """The 3x3 K of the colour camera."""
    return np.array([[FX, 0.0, CX], [0.0, FY, CY], [0.0, 0.0, 1.0]])


def tiny_projection_matrix(K: np.ndarray, width: int, height: int, near: float = NEAR,
                           far: float = FAR) -> list:
    """OpenGL projection matrix (column-major, 16) under which TinyRenderer's pixel (u, v) sees the
    pinhole ray K^-1 [u, v, 1]: its screen x is u, its screen y is height - 1 - v."""
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    proj = np.zeros((4, 4))
    proj[0, 0] = 2 * fx / width
    proj[1, 1] = 2 * fy / height
    proj[0, 2] = (width - 2 * cx) / width
    proj[1, 2] = -(height - 2 - 2 * cy) / height
    proj[2, 2] = -(far + near) / (far - near)
    proj[2, 3] = -2 * far * near / (far - near)
    proj[3, 2] = -1.0
    return proj.T.flatten().tolist()


@dataclasses.dataclass(frozen=True)
class DepthNoise:
    """D435-like depth errors: sigma(z) = sigma_0 + sigma_z2 z^2, 1 mm steps, missing readings."""

    sigma_0: float = 0.8e-3      # m
    sigma_z2: float = 1.5e-3     # 1/m
    edge_jump: float = 0.01      # m: a 4-neighbour nearer or farther by more makes a depth edge
    edge_dropout: float = 0.5    # probability that a depth-edge pixel has no reading
    dropout: float = 0.002       # probability that any pixel has no reading
    min_depth: float = 0.28      # m: nearer readings are missing

    def sigma(self, z):
        """Standard deviation (m) of a reading at depth z (m)."""
        return self.sigma_0 + self.sigma_z2 * np.square(z)

    def apply(self, depth: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """(h, w) uint16 millimetres (0 = no reading) of the true depth (h, w) in metres."""
        noisy = depth + rng.standard_normal(depth.shape, dtype=np.float32) * self.sigma(depth)
        chance = np.where(edge_pixels(depth, self.edge_jump), self.edge_dropout, self.dropout)
        missing = (rng.random(depth.shape, dtype=np.float32) < chance) | (depth < self.min_depth)
        return to_millimetres(np.where(missing, 0.0, noisy))


@dataclasses.dataclass(frozen=True)
class ColourNoise:
    """A colour sensor's image: the optics' blur (Gaussian, sigma in px) and per-pixel read noise
    (Gaussian, in 8-bit levels per channel), so that a mask cannot count on razor-sharp edges."""

    blur_px: float = 0.7
    sigma: float = 3.0

    def apply(self, colour: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """(h, w, 3) uint8 RGB as the sensor reads the true (h, w, 3) image."""
        blurred = cv2.GaussianBlur(colour.astype(np.float32), (0, 0), self.blur_px)
        noisy = blurred + rng.standard_normal(colour.shape, dtype=np.float32) * np.float32(self.sigma)
        return np.clip(np.rint(noisy), 0, 255).astype(np.uint8)


def edge_pixels(depth: np.ndarray, jump: float) -> np.ndarray:
    """(h, w) bool: pixels with a 4-neighbour whose depth differs by more than `jump` (m)."""
    edges = np.zeros(depth.shape, dtype=bool)
    step_v = np.abs(np.diff(depth, axis=0)) > jump
    step_u = np.abs(np.diff(depth, axis=1)) > jump
    edges[1:] |= step_v
    edges[:-1] |= step_v
    edges[:, 1:] |= step_u
    edges[:, :-1] |= step_u
    return edges


def to_millimetres(depth: np.ndarray) -> np.ndarray:
    """(h, w) uint16 millimetres of a depth in metres, rounded; 0 where it is not in (0, 65.535] m."""
    mm = np.rint(np.asarray(depth, dtype=float) * 1000.0)
    mm[~((mm > 0) & (mm < 65536))] = 0
    return mm.astype(np.uint16)


@dataclasses.dataclass
class RgbdFrame:
    """One rendering: what the camera would see without sensor noise, and the truth."""

    colour: np.ndarray        # (h, w, 3) uint8 RGB
    depth: np.ndarray         # (h, w) float64 m along the optical axis
    segmentation: np.ndarray  # (h, w) int32 body id per pixel; -1 = the table top (or the board)
    mask: np.ndarray          # (h, w) uint8, 255 on the object's pixels


class RgbdCamera:
    """The D435-like camera at `camera_pose(camera_seed)`, with depth noise from `noise_seed`.

    `render` gives the true frame; `depth_mm` the sensor's 16UC1 reading of its depth (noisy
    unless `noise` is false, quantised either way); successive frames draw new noise from one
    generator, so a noise seed gives the same sequence of frames.
    """

    def __init__(self, camera_seed: int = 0, noise_seed: int = 0, noise: bool = True,
                 depth_noise: DepthNoise = DepthNoise(), colour_noise: ColourNoise = ColourNoise()):
        position, quaternion = camera_pose(camera_seed)
        self.camera = Camera(K=intrinsics(), width=WIDTH, height=HEIGHT, position=position,
                             quaternion=quaternion)
        self.noise = depth_noise if noise else None
        self.colour_noise = colour_noise
        self._rng = np.random.default_rng(noise_seed)
        self._view = self.camera.view_matrix()
        self._rotation = self.camera.rotation()
        self._backgrounds: dict = {}

    @property
    def K(self) -> np.ndarray:
        return self.camera.K

    def info(self) -> dict:
        """K, width, height, position and quaternion (xyzw) of camera_optical in table."""
        return self.camera.info()

    def project(self, points) -> np.ndarray:
        """Table points (N, 3) -> pixels (N, 2) (u column, v row)."""
        return self.camera.project(points)

    def plane_depth(self, z: float = 0.0) -> np.ndarray:
        """(h, w) depth (m, along the optical axis) of the horizontal plane at height z; inf where
        a pixel's ray does not meet it in front of the camera."""
        v, u = np.mgrid[0:HEIGHT, 0:WIDTH]
        rays = np.stack([u, v, np.ones_like(u)], axis=-1) @ np.linalg.inv(self.K).T
        down = rays @ self._rotation[2]                   # table z of each ray (camera z = 1)
        with np.errstate(divide='ignore'):
            depth = (z - self.camera.position[2]) / down
        return np.where(depth > 0, depth, np.inf)

    def plane_homography(self, z: float = 0.0) -> np.ndarray:
        """3x3: table (x, y, 1) on the plane at height z -> pixel (u, v, 1), up to scale."""
        p = np.asarray(self.camera.position)
        return self.K @ self._rotation.T @ np.array([[1.0, 0.0, -p[0]], [0.0, 1.0, -p[1]],
                                                     [0.0, 0.0, z - p[2]]])

    def render(self, client: int, body: int | None = None, board=None) -> RgbdFrame:
        """The true frame of the world `client`: `body` (the object) painted OBJECT_RGBA gives the
        mask; `board` (a charuco_board.CharucoBoardBody, or None) is drawn when it is visible."""
        if body is not None:
            pb.changeVisualShape(body, -1, rgbaColor=OBJECT_RGBA, physicsClientId=client)
        shown = board is not None and board.visible
        colour, depth = (a.copy() for a in self._background(board if shown else None))
        segmentation = np.full((HEIGHT, WIDTH), -1, dtype=np.int32)
        skip = {board.body} if board is not None else set()
        window = self._draw_bodies(client, skip)
        if window is not None:
            (u0, v0), rgb, z, seg = window
            h, w = seg.shape
            drawn = seg >= 0
            for full, part in ((colour, rgb), (depth, z), (segmentation, seg)):
                view = full[v0:v0 + h, u0:u0 + w]
                view[drawn] = part[drawn]
        mask = np.zeros(segmentation.shape, np.uint8)
        if body is not None:
            mask[segmentation == body] = 255
        return RgbdFrame(colour, depth, segmentation, mask)

    def depth_mm(self, depth: np.ndarray) -> np.ndarray:
        """The sensor's 16UC1 reading (mm, 0 = none) of a true depth image (m)."""
        return to_millimetres(depth) if self.noise is None else self.noise.apply(depth, self._rng)

    def colour_reading(self, colour: np.ndarray) -> np.ndarray:
        """The sensor's reading of a true colour image (blurred and noisy unless `noise` is off)."""
        return colour if self.noise is None else self.colour_noise.apply(colour, self._rng)

    # ---- drawing ----------------------------------------------------------------------------
    def _background(self, board) -> tuple[np.ndarray, np.ndarray]:
        """(colour, depth) of the table top, with the board on it when `board` is given (cached)."""
        key = None if board is None else id(board)
        if key not in self._backgrounds:
            colour = np.empty((HEIGHT, WIDTH, 3), np.uint8)
            colour[:] = TABLE_RGB
            depth = self.plane_depth()
            if board is not None:
                colour, depth = self._with_board(board, colour, depth)
            self._backgrounds[key] = colour, depth
        return self._backgrounds[key]

    def _with_board(self, board, colour, depth):
        """The board drawn onto the table's colour and depth: its texture area-averaged to about
        the size of a pixel, then warped bilinearly (anti-aliased like a camera's image)."""
        factor = max(1, int(self.camera.position[2] / self.K[0, 0] / board.texel))
        h, w = board.texture.shape
        size = (max(1, round(w / factor)), max(1, round(h / factor)))
        texture = cv2.resize(board.texture, size, interpolation=cv2.INTER_AREA)
        sx, sy = w / size[0], h / size[1]
        to_texel = np.array([[sx, 0.0, (sx - 1) / 2], [0.0, sy, (sy - 1) / 2], [0.0, 0.0, 1.0]])
        lit = BOARD_BLACK + texture.astype(np.float32) * ((BOARD_WHITE - BOARD_BLACK) / 255.0)
        H = self.plane_homography(LIFT) @ board.texel_to_table() @ to_texel
        grey = cv2.warpPerspective(lit, H, (WIDTH, HEIGHT), flags=cv2.INTER_LINEAR,
                                   borderMode=cv2.BORDER_CONSTANT, borderValue=-1.0)
        inside = grey >= 0
        colour = colour.copy()
        colour[inside] = np.clip(np.rint(grey[inside]), 0, 255).astype(np.uint8)[:, None]
        depth = np.where(inside, self.plane_depth(LIFT), depth)
        return colour, depth

    def _draw_bodies(self, client: int, skip: set):
        """TinyRenderer's image of the bodies in view, in the smallest window around them:
        ((u0, v0), rgb, depth, segmentation) or None when none is in view. Links out of view
        and the bodies in `skip` are made transparent meanwhile (the renderer skips those)."""
        hidden, boxes = [], []
        for i in range(pb.getNumBodies(physicsClientId=client)):
            body = pb.getBodyUniqueId(i, physicsClientId=client)
            links = {}
            for shape in pb.getVisualShapeData(body, physicsClientId=client):
                if shape[7][3] > 0:          # a transparent one (the table) is skipped anyway
                    links.setdefault(shape[1], shape[7])
            for link, rgba in links.items():
                box = None if body in skip else self._box(
                    pb.getAABB(body, link, physicsClientId=client))
                if box is None:
                    hidden.append((body, link, rgba))
                    pb.changeVisualShape(body, link, rgbaColor=(*rgba[:3], 0.0),
                                         physicsClientId=client)
                else:
                    boxes.append(box)
        try:
            if not boxes:
                return None
            u0, v0 = np.min([b[:2] for b in boxes], axis=0)
            u1, v1 = np.max([b[2:] for b in boxes], axis=0)
            return (u0, v0), *self._render_window(client, u0, v0, u1 - u0, v1 - v0)
        finally:
            for body, link, rgba in hidden:
                pb.changeVisualShape(body, link, rgbaColor=rgba, physicsClientId=client)

    def _box(self, aabb):
        """Pixel window (u0, v0, u1, v1) (u1, v1 exclusive) that holds the part in front of the
        near plane of a world box grown by AABB_MARGIN, clipped to the image; None when it is out
        of view. A point box (a link without a collision shape) may be anywhere: the image."""
        if np.all(np.subtract(aabb[1], aabb[0]) <= 0.0):
            return 0, 0, WIDTH, HEIGHT
        lo, hi = np.asarray(aabb[0]) - AABB_MARGIN, np.asarray(aabb[1]) + AABB_MARGIN
        corners = np.array([[(lo, hi)[i >> k & 1][k] for k in range(3)] for i in range(8)])
        p_cam = (corners - self.camera.position) @ self._rotation
        z = p_cam[:, 2]
        crossings = [p_cam[i] + (p_cam[j] - p_cam[i]) * (NEAR - z[i]) / (z[j] - z[i])
                     for i in range(8) for j in (i | 1, i | 2, i | 4)
                     if j != i and (z[i] - NEAR) * (z[j] - NEAR) < 0]
        points = np.vstack([p_cam[z >= NEAR], *crossings]) if crossings else p_cam[z >= NEAR]
        if len(points) == 0:
            return None
        uv = points @ self.K.T
        uv = uv[:, :2] / uv[:, 2:]
        u0, v0 = np.maximum(np.floor(uv.min(axis=0)).astype(int), 0)
        u1, v1 = np.minimum(np.ceil(uv.max(axis=0)).astype(int) + 1, (WIDTH, HEIGHT))
        return None if u0 >= u1 or v0 >= v1 else (u0, v0, u1, v1)

    def _render_window(self, client: int, u0: int, v0: int, w: int, h: int):
        """TinyRenderer's (rgb, depth, segmentation) of the pixels [v0, v0 + h) x [u0, u0 + w)."""
        K = self.K.copy()
        K[0, 2] -= u0
        K[1, 2] -= v0
        _, _, rgba, zbuffer, seg = pb.getCameraImage(
            w, h, self._view, tiny_projection_matrix(K, w, h), shadow=0,
            lightDirection=LIGHT_DIRECTION, renderer=pb.ER_TINY_RENDERER,
            physicsClientId=client, **LIGHT)
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(h, w, 4)[:, :, :3]
        zbuffer = np.asarray(zbuffer, dtype=float).reshape(h, w)
        depth = FAR * NEAR / (FAR - (FAR - NEAR) * zbuffer)
        return rgb, depth, np.asarray(seg, dtype=np.int32).reshape(h, w)
