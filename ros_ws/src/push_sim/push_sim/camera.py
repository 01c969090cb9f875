"""The top-down pinhole camera of docs/ARCHITECTURE.md and its PyBullet rendering.

OpenGL matrices are built from K so that PyBullet's pixels are the pinhole's pixels: pixel
(u, v) (column, row, centre of the top-left pixel = (0, 0)) sees the ray through
K^-1 [u, v, 1]. With the image row 0 at the top, the OpenGL frustum edges are at
u = -0.5 and u = W - 0.5, hence the (W - 1 - 2 cx) terms below (zero for cx = (W-1)/2).
"""
import dataclasses

import numpy as np
import pybullet as pb

WIDTH = HEIGHT = 256
FOCAL = 500.0
POSITION = (0.0, 0.0, 1.5)
QUATERNION_XYZW = (1.0, 0.0, 0.0, 0.0)   # camera_optical in table: x = +x, y = -y, z = -z
NEAR, FAR = 0.5, 2.0


@dataclasses.dataclass(frozen=True)
class Camera:
    """Pinhole intrinsics and the pose of `camera_optical` in `table`."""

    K: np.ndarray = dataclasses.field(default_factory=lambda: np.array(
        [[FOCAL, 0.0, (WIDTH - 1) / 2], [0.0, FOCAL, (HEIGHT - 1) / 2], [0.0, 0.0, 1.0]]))
    width: int = WIDTH
    height: int = HEIGHT
    position: tuple = POSITION
    quaternion: tuple = QUATERNION_XYZW

    def rotation(self) -> np.ndarray:
        """Rotation matrix of camera_optical in table (columns: optical axes in table)."""
        return np.asarray(pb.getMatrixFromQuaternion(self.quaternion)).reshape(3, 3)

    def project(self, points: np.ndarray) -> np.ndarray:
        """Table points (N, 3) -> pixel coordinates (N, 2) (u column, v row)."""
        p_cam = (np.asarray(points, dtype=float) - self.position) @ self.rotation()
        uvw = p_cam @ self.K.T
        return uvw[:, :2] / uvw[:, 2:3]

    def view_matrix(self) -> list:
        """OpenGL view matrix (column-major, 16); the OpenGL camera is the optical frame with
        y and z flipped."""
        r_gl = self.rotation() @ np.diag([1.0, -1.0, -1.0])
        world_to_cam = np.eye(4)
        world_to_cam[:3, :3] = r_gl.T
        world_to_cam[:3, 3] = -r_gl.T @ np.asarray(self.position)
        return world_to_cam.T.flatten().tolist()

    def projection_matrix(self, near: float = NEAR, far: float = FAR) -> list:
        """OpenGL projection matrix (column-major, 16) equivalent to K."""
        fx, fy, cx, cy = self.K[0, 0], self.K[1, 1], self.K[0, 2], self.K[1, 2]
        w, h = self.width, self.height
        proj = np.zeros((4, 4))
        proj[0, 0] = 2 * fx / w
        proj[1, 1] = 2 * fy / h
        proj[0, 2] = (w - 1 - 2 * cx) / w
        proj[1, 2] = -(h - 1 - 2 * cy) / h
        proj[2, 2] = -(far + near) / (far - near)
        proj[2, 3] = -2 * far * near / (far - near)
        proj[3, 2] = -1.0
        return proj.T.flatten().tolist()

    def info(self) -> dict:
        """The dict of PushWorld.camera_info(): K, width, height, position, quaternion (xyzw)."""
        return {'K': self.K.copy(), 'width': self.width, 'height': self.height,
                'position': tuple(self.position), 'quaternion': tuple(self.quaternion)}

    def render_mask(self, client: int, body_id: int) -> np.ndarray:
        """A (height, width) uint8 mask, 255 where the segmentation buffer shows `body_id`."""
        _, _, _, _, seg = pb.getCameraImage(
            self.width, self.height, self.view_matrix(), self.projection_matrix(),
            shadow=0, renderer=pb.ER_TINY_RENDERER, physicsClientId=client)
        seg = np.asarray(seg).reshape(self.height, self.width)
        return np.where(seg == body_id, 255, 0).astype(np.uint8)
