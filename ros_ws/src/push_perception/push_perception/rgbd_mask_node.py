"""rgbd_mask node: a calibrated RGB-D camera's colour + aligned depth become what the graph reads
from the simulator: `/push/mask`, `/push/camera_info`, the latched `/push/camera_pose`, plus the
object's measured height on `/push/object_height` (std_msgs/Float64, m).

`ros2 run push_perception rgbd_mask --ros-args -p calibration:=FILE` (the calibration YAML of
`push_perception.calibration_file`). Colour and depth (realsense2_camera with
`align_depth.enable:=true`, subscribed best effort: REP 2003's sensor data; `reliable_input`
for a reliable publisher that must lose no frame, as best effort drops about half of the
0.9 MB frames over loopback UDP) are paired by stamp within `sync_slop`; each pair is segmented by
`push_perception.rgbd_segment` (at most `max_rate` pairs a second, by their stamps). The mask has
the depth frame's stamp; `/push/camera_info` (with every segmented frame, mask or not) is the
colour camera's model without distortion (a distorted input is undistorted before segmenting).
Every frame without a mask, and every
mask with a warning, puts its stamp and the reason on `/push/rgbd_status` (std_msgs/String).
"""
from __future__ import annotations

import collections

import numpy as np
import rclpy
from geometry_msgs.msg import PoseStamped
from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Float64, String

from push_perception.calibration_file import load_calibration, pose_matrix
from push_perception.contract import TABLE_FRAME
from push_perception.params import declare
from push_perception.qos import LATCHED, RELIABLE, SENSOR_DATA
from push_perception.rgbd_segment import RgbdSegmenter, SegmentConfig, depth_to_metres
from push_perception.ros_io import camera_info_msg, mask_to_image
from push_perception.spin import spin_until_shutdown

QUEUE = 8           # unpaired colour / depth frames kept, each
SEGMENT_PARAMETERS = {     # SegmentConfig's fields: their descriptions
    'min_height': 'lower pixels are table (m)',
    'max_height': 'higher pixels are not the object but the arm (m); any in view: no mask',
    'workspace': 'object pixels have |x|, |y| <= this in table (m)',
    'min_blob_area': 'smaller blobs are noise (m^2)',
    'edge_jump': 'a depth step to a neighbour that marks a discontinuity (m)',
    'band_px': 'the colour decides within this distance of the depth outline (px)',
    'unknown_px': 'and on depth holes and edges within this distance (px; both 0: depth alone)',
    'min_contrast': 'RGB distance of object and table colours under which the depth decides',
    'arm_gap_px': 'a blob this close to raised non-object pixels is the arm (px)',
    'arm_clear_px': 'more pixels above max_height in the workspace: the arm is in view, no mask',
    'still_change': 'the least height change between two frames that is motion (m)',
    'still_fraction': 'at most this share of the object region may move between two frames',
}
_CHANNELS = {'rgb8': 3, 'bgr8': 3, 'rgba8': 4, 'bgra8': 4}
_DEPTH_TYPES = {'16UC1': np.uint16, 'mono16': np.uint16, '32FC1': np.float32}


def _pixels(msg: Image, dtype, channels: int) -> np.ndarray:
    """The message's pixels as (h, w) or (h, w, channels) of `dtype`; ValueError with the reason."""
    dtype = np.dtype(dtype).newbyteorder('>' if msg.is_bigendian else '<')
    row = msg.width * channels * dtype.itemsize
    data = bytes(msg.data)
    if msg.width == 0 or msg.height == 0 or msg.step < row or len(data) != msg.step * msg.height:
        raise ValueError(f'{msg.encoding} image of {msg.width}x{msg.height} with step {msg.step} '
                         f'cannot hold {len(data)} bytes')
    rows = np.frombuffer(data, np.uint8).reshape(msg.height, msg.step)[:, :row]
    shape = (msg.height, msg.width) + ((channels,) if channels > 1 else ())
    return rows.copy().view(dtype).reshape(shape).astype(dtype.newbyteorder('='))


def colour_from_msg(msg: Image) -> np.ndarray:
    """An rgb8 / bgr8 / rgba8 / bgra8 Image as (h, w, 3) uint8 RGB; ValueError otherwise."""
    if msg.encoding not in _CHANNELS:
        raise ValueError(f"colour encoding must be one of {', '.join(_CHANNELS)}, "
                         f"got '{msg.encoding}'")
    pixels = _pixels(msg, np.uint8, _CHANNELS[msg.encoding])[..., :3]
    return np.ascontiguousarray(pixels[..., ::-1] if msg.encoding.startswith('bgr') else pixels)


def depth_from_msg(msg: Image) -> np.ndarray:
    """A 16UC1 (mm) or 32FC1 (m) depth Image as float32 metres, NaN for no reading (REP 118)."""
    if msg.encoding not in _DEPTH_TYPES:
        raise ValueError(f"depth encoding must be 16UC1 (mm) or 32FC1 (m), got '{msg.encoding}'")
    return depth_to_metres(_pixels(msg, _DEPTH_TYPES[msg.encoding], 1), msg.encoding)


def _seconds(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


class RgbdMask(Node):
    def __init__(self):
        super().__init__('rgbd_mask')

        def param(name, default, description):
            return declare(self, name, default, description, read_only=True)

        color_topic = param('color_topic', '/camera/camera/color/image_raw',
                            'colour image (rgb8, bgr8, rgba8, bgra8)')
        depth_topic = param('depth_topic', '/camera/camera/aligned_depth_to_color/image_raw',
                            'depth aligned to the colour image (16UC1 mm or 32FC1 m)')
        info_topic = param('info_topic', '/camera/camera/color/camera_info', 'the colour camera model')
        calibration = param('calibration', '', 'calibration YAML (camera_pose, table_plane) of the '
                                               'camera over the table; required')
        self._frame_id = param('camera_frame', 'camera_optical',
                               'frame_id of /push/mask and /push/camera_info')
        self._slop = float(param('sync_slop', 0.02, 'colour and depth stamps this close (s) pair up'))
        max_rate = float(param('max_rate', 10.0, 'at most this many frames a second are segmented '
                                                 '(by stamp; 0 = every pair)'))
        self._period = 1.0 / max_rate if max_rate > 0 else 0.0
        self._throttle = float(param('warn_throttle_s', 2.0,
                                     'at most one log line per period per kind (s)'))
        reliable = bool(param('reliable_input', False,
                              'subscribe the camera topics RELIABLE instead of best effort: no '
                              'frame lost from a reliable publisher (the sim), but no match with '
                              'a best-effort one'))
        chosen = {name: param(name, getattr(SegmentConfig, name), text)
                  for name, text in SEGMENT_PARAMETERS.items()}
        try:
            self._segmenter = RgbdSegmenter(SegmentConfig(**chosen))
        except ValueError as err:
            self.get_logger().error(f'segmentation parameters refused ({err}): using the defaults')
            self._segmenter = RgbdSegmenter()
        self._colours = collections.deque(maxlen=QUEUE)
        self._depths = collections.deque(maxlen=QUEUE)
        self._info_key = None
        self._camera_problem = 'no camera_info received yet'
        self._last_stamp = None
        self._mask_pub = self.create_publisher(Image, '/push/mask', RELIABLE)
        self._info_pub = self.create_publisher(CameraInfo, '/push/camera_info', RELIABLE)
        self._pose_pub = self.create_publisher(PoseStamped, '/push/camera_pose', LATCHED)
        self._height_pub = self.create_publisher(Float64, '/push/object_height', RELIABLE)
        self._status_pub = self.create_publisher(String, '/push/rgbd_status', RELIABLE)
        self._pose_problem = self._load(calibration)
        qos = RELIABLE if reliable else SENSOR_DATA
        self.create_subscription(Image, color_topic, self._on_colour, qos)
        self.create_subscription(Image, depth_topic, self._on_depth, qos)
        self.create_subscription(CameraInfo, info_topic, self._on_info, qos)

    def _load(self, path: str) -> str:
        """Set the camera pose from the calibration file and latch it; the reason when it fails."""
        if not path:
            problem = 'no calibration: start with -p calibration:=FILE'
            self.get_logger().error(problem)
            return problem
        try:
            cal = load_calibration(path)
            pose = cal['camera_pose']
            plane = cal['table_plane']
            self._segmenter.set_pose(pose_matrix(pose['position'], pose['orientation']),
                                     (plane['normal'], plane['offset']))
        except ValueError as err:
            self.get_logger().error(f'calibration refused: {err}')
            return f'calibration refused: {err}'
        msg = PoseStamped()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = TABLE_FRAME
        p, q = pose['position'], pose['orientation']
        msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = (float(v) for v in p)
        o = msg.pose.orientation
        o.x, o.y, o.z, o.w = (float(v) for v in q)
        self._pose_pub.publish(msg)
        self.get_logger().info(f'camera pose from {path}: ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m')
        return ''

    def _on_info(self, msg: CameraInfo) -> None:
        key = (tuple(msg.k), tuple(msg.d), msg.width, msg.height, msg.distortion_model)
        if key == self._info_key:
            return
        self._info_key = key
        try:
            self._segmenter.set_camera(msg.k, msg.width, msg.height, msg.d, msg.distortion_model)
            self._camera_problem = ''
            undistorted = ', undistorted' if any(msg.d) else ''
            self.get_logger().info(f'camera model {msg.width}x{msg.height}, fx {msg.k[0]:.1f}'
                                   f'{undistorted}')
        except ValueError as err:
            self._camera_problem = f'camera_info refused: {err}'
            self.get_logger().warning(self._camera_problem, throttle_duration_sec=self._throttle)

    def _on_colour(self, msg: Image) -> None:
        self._colours.append(msg)
        self._pair()

    def _on_depth(self, msg: Image) -> None:
        self._depths.append(msg)
        self._pair()

    def _pair(self) -> None:
        """Segment the newest depth frame that has a colour frame within the slop."""
        for depth in reversed(self._depths):
            t = _seconds(depth.header.stamp)
            best = min(self._colours, key=lambda c: abs(_seconds(c.header.stamp) - t), default=None)
            if best is not None and abs(_seconds(best.header.stamp) - t) <= self._slop + 1e-9:
                while self._depths and self._depths[0] is not depth:
                    self._depths.popleft()
                self._depths.popleft()
                while self._colours and self._colours[0] is not best:
                    self._colours.popleft()
                self._colours.popleft()
                self._process(best, depth)
                return

    def _process(self, colour_msg: Image, depth_msg: Image) -> None:
        t = _seconds(depth_msg.header.stamp)
        if self._last_stamp is not None and 0.0 <= t - self._last_stamp < self._period:
            return
        if self._last_stamp is not None and t < self._last_stamp:
            self._segmenter.reset()                   # time went back: a new recording or a reset
        self._last_stamp = t
        stamp = depth_msg.header.stamp
        try:
            result = self._segment(colour_msg, depth_msg)
        except Exception as err:          # a bug met by an odd frame refuses it; the node goes on
            self.get_logger().error(f'segmentation failed: {type(err).__name__}: {err}')
            result = f'segmentation failed: {type(err).__name__}: {err}'
        if not self._camera_problem and not self._pose_problem:     # the model, with every frame
            K, w, h = self._segmenter.camera_matrix, *self._info_key[2:4]
            self._info_pub.publish(camera_info_msg(K, w, h, stamp, self._frame_id))
        if isinstance(result, str):
            self._status(stamp, result)
            return
        if result.mask is None:
            self._status(stamp, result.reason)
            return
        self._mask_pub.publish(mask_to_image(result.mask, stamp, self._frame_id))
        self._height_pub.publish(Float64(data=float(result.height)))
        for warning in result.warnings:
            self._status(stamp, f'warning: {warning}')

    def _segment(self, colour_msg: Image, depth_msg: Image):
        """The segmentation's result, or the reason (a string) when the frame cannot be used."""
        if self._pose_problem:
            return self._pose_problem
        if self._camera_problem:
            return self._camera_problem
        try:
            colour = colour_from_msg(colour_msg)
        except ValueError as err:
            return f'colour image refused: {err}'
        try:
            depth = depth_from_msg(depth_msg)
        except ValueError as err:
            return f'depth image refused: {err}'
        return self._segmenter.segment(colour, depth)

    def _status(self, stamp, reason: str) -> None:
        self._status_pub.publish(String(data=f'{stamp.sec}.{stamp.nanosec:09d}: {reason}'))
        if reason.startswith('warning'):
            self.get_logger().warning(reason, throttle_duration_sec=self._throttle)
        else:
            self.get_logger().info(f'no mask: {reason}', throttle_duration_sec=self._throttle)


def main(args=None):
    rclpy.init(args=args)
    spin_until_shutdown(RgbdMask())


if __name__ == '__main__':
    main()
