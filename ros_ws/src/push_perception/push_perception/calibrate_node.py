"""`ros2 run push_perception calibrate --out FILE`: the camera's pose in `table` from a ChArUco
board on the table, seen by a RealSense-like RGB-D camera (realsense2_camera's default topics).

Waits (`--timeout`) for a CameraInfo, one colour image and `--frames` aligned depth images,
averages the depth, calibrates (`push_perception.charuco_calibration`), prints the pose and its
quality and writes the calibration YAML (`push_perception.calibration_file`). Exit code 0 on
success, 1 with the reason on stderr when no images came or the calibration failed, 2 for a bad
command line.

`--base-points FILE` adds the robot's `base` frame in `table` from touched points (the rigid
Kabsch fit unless `--base-fit planar`), a YAML file of at least 3 non-collinear points:
```yaml
points:
  - base: [x, y, z]      # the pusher tip in the robot's base frame (m), forward kinematics
    table: [x, y, z]     # the same point in table (m)
  - base: [x, y, z]
    corner: 12           # or: the board's chessboard corner with this id (at table z = 0)
```
"""
from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, Image

from push_perception import base_fit, calibration_file, charuco_calibration, charuco_frame
from push_perception.charuco_calibration import BoardSpec, CalibrationError
from push_perception.cli import parse_strict
from push_perception.qos import RELIABLE, SENSOR_DATA

COLOR_TOPIC = '/camera/camera/color/image_raw'
DEPTH_TOPIC = '/camera/camera/aligned_depth_to_color/image_raw'
INFO_TOPIC = '/camera/camera/color/camera_info'
_CHANNELS = {'mono8': 1, '8UC1': 1, 'rgb8': 3, 'bgr8': 3, 'rgba8': 4, 'bgra8': 4,
             '16UC1': 1, 'mono16': 1, '32FC1': 1}
_DTYPES = {'16UC1': np.uint16, 'mono16': np.uint16, '32FC1': np.float32}


def image_array(msg) -> np.ndarray:
    """A sensor_msgs/Image as (h, w) or (h, w, 3) RGB; ValueError for an unsupported encoding
    or inconsistent sizes."""
    if msg.encoding not in _CHANNELS:
        raise ValueError(f"unsupported image encoding '{msg.encoding}'")
    channels, dtype = _CHANNELS[msg.encoding], np.dtype(_DTYPES.get(msg.encoding, np.uint8))
    dtype = dtype.newbyteorder('>' if msg.is_bigendian else '<')
    row = msg.width * channels * dtype.itemsize
    data = np.frombuffer(bytes(msg.data), dtype=np.uint8)
    if msg.width == 0 or msg.height == 0 or msg.step < row or data.size != msg.step * msg.height:
        raise ValueError(f'{msg.encoding} image of {msg.width}x{msg.height} with step {msg.step} '
                         f'cannot hold {data.size} bytes')
    pixels = data.reshape(msg.height, msg.step)[:, :row].copy().view(dtype).astype(dtype.newbyteorder('='))
    pixels = pixels.reshape(msg.height, msg.width, channels) if channels > 1 else pixels
    if msg.encoding.startswith('bgr'):
        pixels = pixels[:, :, 2::-1]
    return np.ascontiguousarray(pixels[:, :, :3]) if channels == 4 else pixels


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='calibrate', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--out', required=True, help='the calibration YAML to write')
    parser.add_argument('--color-topic', default=COLOR_TOPIC)
    parser.add_argument('--depth-topic', default=DEPTH_TOPIC,
                        help='depth aligned to colour, 16UC1 mm or 32FC1 m')
    parser.add_argument('--info-topic', default=INFO_TOPIC, help="the colour camera's CameraInfo")
    parser.add_argument('--timeout', type=float, default=15.0, help='s to wait for the images')
    parser.add_argument('--frames', type=int, default=5, help='depth frames to average')
    parser.add_argument('--reliable', action='store_true',
                        help='subscribe reliably (a reliable publisher, e.g. the sim: a best-effort '
                             'subscription can lose large frames over the network)')
    parser.add_argument('--squares', type=int, nargs=2, default=list(charuco_frame.SQUARES),
                        metavar=('NX', 'NY'), help='board squares (columns, rows)')
    parser.add_argument('--square-length', type=float, default=charuco_frame.SQUARE_LENGTH, help='m')
    parser.add_argument('--marker-length', type=float, default=charuco_frame.MARKER_LENGTH, help='m')
    parser.add_argument('--dictionary', default=charuco_frame.DICTIONARY)
    parser.add_argument('--min-corners', type=int, default=8, help='board corners needed')
    parser.add_argument('--base-points', default='', help='YAML of touched points: adds robot_base')
    parser.add_argument('--base-fit', choices=sorted(base_fit.FITS), default='rigid',
                        help='rigid: full 6-DoF fit; planar: base z = table z (x, y, z, yaw)')
    return parser


class FrameCollector(Node):
    """Keeps the latest colour image and CameraInfo and the last `frames` depth images."""

    def __init__(self, color_topic: str, depth_topic: str, info_topic: str, frames: int,
                 qos=SENSOR_DATA):
        super().__init__('calibrate')
        self.topics = {'color': color_topic, 'depth': depth_topic, 'info': info_topic}
        self.frames = frames
        self.color = self.info = None
        self.depths: list = []
        self.rejected = ''
        self.create_subscription(Image, color_topic, self._on_color, qos)
        self.create_subscription(Image, depth_topic, self._on_depth, qos)
        self.create_subscription(CameraInfo, info_topic, self._on_info, qos)

    def _on_color(self, msg: Image) -> None:
        if msg.encoding in _DTYPES:
            self._reject(f"colour image rejected: encoding '{msg.encoding}' is a depth encoding")
            return
        try:
            self.color = image_array(msg)
        except ValueError as err:
            self._reject(f'colour image rejected: {err}')

    def _on_depth(self, msg: Image) -> None:
        if msg.encoding not in _DTYPES:
            self._reject(f"depth image rejected: encoding '{msg.encoding}', expected 16UC1 or 32FC1")
            return
        try:
            self.depths = (self.depths + [image_array(msg)])[-self.frames:]
        except ValueError as err:
            self._reject(f'depth image rejected: {err}')

    def _on_info(self, msg: CameraInfo) -> None:
        k = np.asarray(msg.k, dtype=float)
        if k.size != 9 or not np.all(np.isfinite(k)) or k[0] <= 0 or k[4] <= 0:
            self._reject(f'camera info rejected: K {list(msg.k)} is not a pinhole matrix')
            return
        self.info = msg

    def _reject(self, reason: str) -> None:
        if reason != self.rejected:
            self.get_logger().warning(reason)
            self.rejected = reason

    def ready(self) -> bool:
        return self.color is not None and self.info is not None and len(self.depths) >= self.frames

    def missing(self) -> str:
        """What has not arrived, e.g. 'colour image on /camera/..., camera info on /camera/...'."""
        missing = [f"colour image on {self.topics['color']}"] if self.color is None else []
        if len(self.depths) < self.frames:
            missing.append(f"{self.frames} depth images on {self.topics['depth']} (got {len(self.depths)})")
        if self.info is None:
            missing.append(f"camera info on {self.topics['info']}")
        return ', '.join(missing) + (f' (last rejection: {self.rejected})' if self.rejected else '')


def collect(args, ros_argv=None):
    """(colour, [depth...], CameraInfo) from the topics, or CalibrationError naming what did not
    come within the timeout; `ros_argv` (the command line) gives rclpy its --ros-args."""
    rclpy.init(args=ros_argv)
    node = FrameCollector(args.color_topic, args.depth_topic, args.info_topic, args.frames,
                          RELIABLE if args.reliable else SENSOR_DATA)
    try:
        deadline = time.monotonic() + args.timeout
        while rclpy.ok() and time.monotonic() < deadline and not node.ready():
            rclpy.spin_once(node, timeout_sec=0.05)
        if not node.ready():
            raise CalibrationError(f'no images after {args.timeout:g} s: missing {node.missing()}')
        return node.color, node.depths, node.info
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def _fmt(values, digits: int) -> str:
    return '[' + ', '.join(f'{v:.{digits}f}' for v in values) + ']'


def run(args, ros_argv=None) -> int:
    """Calibrate as `args` say (rclpy initialised with `ros_argv`); returns the exit code."""
    board = BoardSpec(tuple(args.squares), args.square_length, args.marker_length, args.dictionary)
    try:
        board.make()
    except ValueError as err:
        print(f'calibrate: error: {err}', file=sys.stderr)
        return 2
    try:
        fit = None
        if args.base_points:
            base, table = base_fit.load_touched_points(
                args.base_points, charuco_calibration.corner_table_points(board))
            fit = base_fit.FITS[args.base_fit](base, table)
        color, depths, info = collect(args, ros_argv)
        depth = charuco_calibration.average_depth(depths)
        result = charuco_calibration.calibrate(color, depth, np.reshape(info.k, (3, 3)), info.d,
                                               board=board, min_corners=args.min_corners)
    except (CalibrationError, ValueError) as err:
        print(f'calibrate: error: {err}', file=sys.stderr)
        return 1
    T, q = result.T_table_camera, result.quality
    print(f'camera_optical in table: position {_fmt(T[:3, 3], 4)} m, '
          f'rpy {_fmt(charuco_calibration.rpy_deg(T[:3, :3]), 3)} deg')
    print(f"reprojection RMS {q['reprojection_rms_px']:.3f} px over {q['corners']} corners; "
          f"plane RMS {1000.0 * q['plane_rms_m']:.2f} mm over {q['plane_inliers']} depth points "
          f"({len(depths)} frames averaged)")
    print(f"pose std: position {_fmt(q['position_std_mm'], 3)} mm, "
          f"rotation {_fmt(q['rotation_std_deg'], 4)} deg (table x, y, z)")
    fit_numbers = None
    if fit is not None:
        B = fit.T_table_base
        fit_numbers = {'method': fit.method, 'rms_m': fit.rms, 'max_m': fit.max,
                       'points': int(len(fit.residuals))}
        print(f'robot base in table ({fit.method} fit of {len(fit.residuals)} points): position '
              f'{_fmt(B[:3, 3], 4)} m, yaw {math.degrees(math.atan2(B[1, 0], B[0, 0])):.3f} deg, '
              f'residual RMS {1000.0 * fit.rms:.2f} mm, max {1000.0 * fit.max:.2f} mm')
    try:
        calibration_file.save_calibration(
            args.out, T, (result.plane.normal, result.plane.offset), quality=q,
            board=board.as_dict(), robot_base=None if fit is None else fit.T_table_base,
            robot_base_fit=fit_numbers)
    except (OSError, ValueError) as err:
        print(f'calibrate: error: cannot write {args.out}: {err}', file=sys.stderr)
        return 1
    print(f'wrote {args.out}')
    return 0


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parse_strict(_parser(), argv)
    if args.frames < 1 or args.timeout <= 0:
        print('calibrate: error: --frames must be >= 1 and --timeout > 0', file=sys.stderr)
        return 2
    try:
        return run(args, ['calibrate', *argv])
    except (KeyboardInterrupt, ExternalShutdownException):
        print('calibrate: interrupted, nothing written', file=sys.stderr)
        return 130


if __name__ == '__main__':
    sys.exit(main())
