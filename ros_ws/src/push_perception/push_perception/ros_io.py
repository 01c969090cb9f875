"""Conversions between ROS messages and the plain numpy types of the geometry library.

The one place where masks become `sensor_msgs/Image` and back (there is no cv_bridge here), and
where `CameraInfo` + the camera pose become a `CameraModel`.
"""
import numpy as np
from sensor_msgs.msg import CameraInfo, Image

from push_perception.contract import PLANE_HEIGHT


def stamp_ns(stamp) -> int:
    """A builtin_interfaces/Time as integer nanoseconds."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _image(pixels: np.ndarray, encoding: str, stamp, frame_id: str) -> Image:
    """An Image of a contiguous uint8 (h, w) or (h, w, c) array, rows packed (step = w * c)."""
    msg = Image()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.height, msg.width = int(pixels.shape[0]), int(pixels.shape[1])
    msg.encoding = encoding
    msg.is_bigendian = 0
    msg.step = msg.width * (pixels.shape[2] if pixels.ndim == 3 else 1)
    msg.data = pixels.tobytes()
    return msg


def mask_to_image(mask: np.ndarray, stamp, frame_id: str = 'camera_optical') -> Image:
    """A 2-D 0/255 uint8 mask (or a bool mask, True -> 255) as a `mono8` Image (step = width)."""
    mask = np.asarray(mask)
    if mask.dtype == bool:
        mask = mask.astype(np.uint8) * 255
    if mask.ndim != 2:
        raise ValueError(f'mask must be 2-D, got shape {mask.shape}')
    return _image(np.ascontiguousarray(mask, dtype=np.uint8), 'mono8', stamp, frame_id)


def image_to_mask(msg: Image) -> np.ndarray:
    """A `mono8` Image as a (height, width) uint8 array; ValueError with the reason otherwise."""
    if msg.encoding not in ('mono8', '8UC1'):
        raise ValueError(f"mask encoding must be mono8, got '{msg.encoding}'")
    if msg.height == 0 or msg.width == 0:
        raise ValueError(f'mask is empty ({msg.width}x{msg.height})')
    if msg.step < msg.width:
        raise ValueError(f'mask step {msg.step} is smaller than its width {msg.width}')
    data = np.frombuffer(bytes(msg.data), dtype=np.uint8)
    if data.size != msg.step * msg.height:
        raise ValueError(f'mask data has {data.size} bytes, expected step*height = {msg.step * msg.height}')
    return data.reshape(msg.height, msg.step)[:, :msg.width].copy()


def rgb_to_image(rgb: np.ndarray, stamp, frame_id: str = 'scene_camera') -> Image:
    """A (height, width, 3) uint8 RGB array as an `rgb8` Image (step = 3 * width)."""
    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ValueError(f'rgb image must be (h, w, 3) uint8, got {rgb.shape} {rgb.dtype}')
    return _image(np.ascontiguousarray(rgb), 'rgb8', stamp, frame_id)


def image_to_rgb(msg: Image) -> np.ndarray:
    """An `rgb8` Image as a (height, width, 3) uint8 array; ValueError with the reason otherwise."""
    if msg.encoding != 'rgb8':
        raise ValueError(f"encoding must be rgb8, got '{msg.encoding}'")
    data = np.frombuffer(bytes(msg.data), dtype=np.uint8)
    if msg.step < 3 * msg.width or data.size != msg.step * msg.height:
        raise ValueError(f'rgb8 image of {msg.width}x{msg.height} with step {msg.step} cannot '
                         f'hold {data.size} bytes')
    return data.reshape(msg.height, msg.step)[:, :3 * msg.width].reshape(
        msg.height, msg.width, 3).copy()


def depth_to_image(depth_mm: np.ndarray, stamp, frame_id: str) -> Image:
    """A (height, width) uint16 depth in millimetres (0 = no reading) as a little-endian `16UC1`
    Image (step = 2 * width), as realsense2_camera publishes depth."""
    depth_mm = np.asarray(depth_mm)
    if depth_mm.ndim != 2 or depth_mm.dtype != np.uint16:
        raise ValueError(f'depth must be (h, w) uint16 mm, got {depth_mm.shape} {depth_mm.dtype}')
    msg = _image(np.ascontiguousarray(depth_mm, dtype='<u2'), '16UC1', stamp, frame_id)
    msg.step = 2 * msg.width
    return msg


def image_to_depth(msg: Image) -> np.ndarray:
    """A `16UC1` Image as a (height, width) uint16 array of millimetres; ValueError otherwise."""
    if msg.encoding not in ('16UC1', 'mono16'):
        raise ValueError(f"depth encoding must be 16UC1, got '{msg.encoding}'")
    data = np.frombuffer(bytes(msg.data), dtype='>u2' if msg.is_bigendian else '<u2')
    if msg.step < 2 * msg.width or msg.step % 2 or data.size * 2 != msg.step * msg.height:
        raise ValueError(f'16UC1 image of {msg.width}x{msg.height} with step {msg.step} cannot '
                         f'hold {data.size * 2} bytes')
    return data.reshape(msg.height, msg.step // 2)[:, :msg.width].astype(np.uint16)


def camera_info_msg(K, width: int, height: int, stamp, frame_id: str = 'camera_optical') -> CameraInfo:
    """A distortion-free pinhole `CameraInfo` from a 3x3 intrinsic matrix."""
    K = np.asarray(K, dtype=float).reshape(3, 3)
    msg = CameraInfo()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.width, msg.height = int(width), int(height)
    msg.distortion_model = 'plumb_bob'
    msg.d = [0.0] * 5
    msg.k = K.flatten().tolist()
    msg.r = np.eye(3).flatten().tolist()
    msg.p = np.hstack([K, np.zeros((3, 1))]).flatten().tolist()
    return msg


def camera_model_from_msgs(info: CameraInfo, pose_stamped, plane_height: float = PLANE_HEIGHT):
    """A `CameraModel` from `CameraInfo` and the camera's `PoseStamped` in `table`."""
    from push_perception.geometry import CameraModel
    p, q = pose_stamped.pose.position, pose_stamped.pose.orientation
    return CameraModel(np.asarray(info.k, dtype=float).reshape(3, 3), info.width, info.height,
                       (p.x, p.y, p.z), (q.x, q.y, q.z, q.w), plane_height=plane_height)


def state_from_msg(msg):
    """The geometry library's MaskState of an `ObjectState` message (invalid if it is malformed)."""
    from push_perception.geometry import MaskState
    if not msg.valid:
        return MaskState(False, msg.reason or 'invalid object state', int(msg.blob_count))
    contour = np.array([[p.x, p.y] for p in msg.contour], dtype=float).reshape(-1, 2)
    normals = np.array([[n.x, n.y] for n in msg.normals], dtype=float).reshape(-1, 2)
    if len(contour) < 3 or len(normals) != len(contour):
        return MaskState(False, f'object state has {len(contour)} contour points and '
                                f'{len(normals)} normals', int(msg.blob_count))
    numbers = np.concatenate([contour.ravel(), normals.ravel(),
                              [msg.vcom.x, msg.vcom.y, msg.vcom_u, msg.vcom_v, msg.area]])
    if not (np.all(np.isfinite(numbers)) and msg.area > 0):
        return MaskState(False, f'object state has a non-finite value or an area of {msg.area} m^2',
                         int(msg.blob_count))
    return MaskState(True, '', int(msg.blob_count), np.array([msg.vcom.x, msg.vcom.y]),
                     np.array([msg.vcom_u, msg.vcom_v]), float(msg.area), contour, normals)


class CameraTracker:
    """The camera model from the latest CameraInfo and camera pose (frame `table`), for every node.

    `update_info` / `update_pose` return a reason string when the message is refused or the model
    cannot be built, else ''; `model` is the CameraModel once both have arrived (None before).
    """

    def __init__(self, plane_height: float = PLANE_HEIGHT):
        self.plane_height = plane_height
        self.model = None
        self._info = self._pose = None

    def update_info(self, msg: CameraInfo) -> str:
        self._info = msg
        return self._rebuild()

    def update_pose(self, pose_stamped) -> str:
        if pose_stamped.header.frame_id not in ('', 'table'):
            return f"camera pose in frame '{pose_stamped.header.frame_id}', expected 'table': ignored"
        self._pose = pose_stamped
        return self._rebuild()

    def missing(self) -> str:
        """What the model still waits for, e.g. 'camera_info and camera_pose' ('' once built)."""
        if self.model is not None:
            return ''
        parts = [n for n, m in (('camera_info', self._info), ('camera_pose', self._pose)) if m is None]
        return ' and '.join(parts) or 'a valid camera model'

    def _rebuild(self) -> str:
        if self._info is None or self._pose is None:
            return ''
        try:
            self.model = camera_model_from_msgs(self._info, self._pose, self.plane_height)
        except ValueError as err:
            return f'camera info/pose rejected: {err}'
        return ''
