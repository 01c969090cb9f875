"""The sim's RealSense-like camera on ROS (`camera:=rgbd`): what realsense2_camera publishes for a
D435 over the table, plus the truth for evaluation and the calibration board's switch.

Topics (all RELIABLE, frame `camera_color_optical_frame`, one stamp per frame):
- `/camera/camera/color/image_raw` (rgb8) and `/camera/camera/color/camera_info`;
- `/camera/camera/aligned_depth_to_color/image_raw` (16UC1 millimetres, 0 = no reading) and its
  `camera_info` (the colour camera's model: the depth is aligned to it);
- `/sim/mask` (mono8 0/255, the exact object mask in the colour pixels: evaluation only);
- `/sim/camera_pose` (LATCHED PoseStamped in `table`: the true pose of the colour camera's optical
  frame, as /push/camera_pose gives the mask camera's).
Service `/sim/board` (std_srvs/SetBool): true shows the ChArUco board, false hides it.

The sim node renders a frame (`publish`, under its world lock) wherever it would publish a mask:
after a reset, right after each push has settled, and at `mask_rate` while idle; the sim publishes
no /push/mask, /push/camera_info or /push/camera_pose then (a segmentation node makes them from
these topics).
"""
from __future__ import annotations

import math

from geometry_msgs.msg import PoseStamped
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from sensor_msgs.msg import CameraInfo, Image
from std_srvs.srv import SetBool

from push_perception.contract import TABLE_FRAME
from push_perception.qos import LATCHED, RELIABLE
from push_perception.ros_io import camera_info_msg, depth_to_image, mask_to_image, rgb_to_image
from push_sim.charuco_board import CharucoBoardBody
from push_sim.rgbd_camera import COLOUR_FRAME, HEIGHT, WIDTH, RgbdCamera

COLOUR_TOPIC = '/camera/camera/color/image_raw'
COLOUR_INFO_TOPIC = '/camera/camera/color/camera_info'
DEPTH_TOPIC = '/camera/camera/aligned_depth_to_color/image_raw'
DEPTH_INFO_TOPIC = '/camera/camera/aligned_depth_to_color/camera_info'
MASK_TOPIC = '/sim/mask'
POSE_TOPIC = '/sim/camera_pose'
BOARD_SERVICE = '/sim/board'
CAMERAS = ('mask', 'rgbd')

RGBD_PARAMETERS = {
    'camera': ('mask', "'mask' (the top-down object mask on /push/mask) or 'rgbd' (a D435-like "
                       'RGB-D camera on /camera/camera/..., frames at mask_rate)'),
    'camera_seed': (0, 'rgbd: seed of the camera pose perturbation (2-4 deg, 1-3 cm); '
                       '-1 = the nominal pose'),
    'noise_seed': (0, 'rgbd: seed of the sensor noise'),
    'depth_noise': (True, 'rgbd: D435-like depth noise and missing readings, and the colour '
                          "image's blur and read noise; false = exact colour, depth in 1 mm steps"),
    'board': (True, 'rgbd: the ChArUco calibration board lies on the table at start '
                    '(/sim/board shows or hides it)'),
}


def make_rgbd_publisher(node, world, lock, params: dict) -> 'RgbdPublisher | None':
    """The RgbdPublisher for `camera:=rgbd`, None for `camera:=mask`; ValueError otherwise."""
    if params['camera'] not in CAMERAS:
        raise ValueError(f"camera must be one of {', '.join(CAMERAS)}, got '{params['camera']}'")
    if params['camera'] == 'mask':
        return None
    return RgbdPublisher(node, world, lock, params['camera_seed'], params['noise_seed'],
                         params['depth_noise'], params['board'])


class RgbdPublisher:
    """The camera's publishers and the board service on the sim node, rendering `world`."""

    def __init__(self, node, world, lock, camera_seed: int = 0, noise_seed: int = 0,
                 depth_noise: bool = True, board: bool = True):
        self._node, self._world, self._lock = node, world, lock
        self.camera = RgbdCamera(camera_seed, noise_seed, depth_noise)
        self.board = CharucoBoardBody(visible=board)
        self._colour_pub = node.create_publisher(Image, COLOUR_TOPIC, RELIABLE)
        self._colour_info_pub = node.create_publisher(CameraInfo, COLOUR_INFO_TOPIC, RELIABLE)
        self._depth_pub = node.create_publisher(Image, DEPTH_TOPIC, RELIABLE)
        self._depth_info_pub = node.create_publisher(CameraInfo, DEPTH_INFO_TOPIC, RELIABLE)
        self._mask_pub = node.create_publisher(Image, MASK_TOPIC, RELIABLE)
        self._pose_pub = node.create_publisher(PoseStamped, POSE_TOPIC, LATCHED)
        node.create_service(SetBool, BOARD_SERVICE, self._on_board,
                            callback_group=MutuallyExclusiveCallbackGroup())
        self._publish_pose()
        info = self.camera.info()
        x, y, z = info['position']
        tilt = math.degrees(math.acos(min(1.0, -self.camera.camera.rotation()[2, 2])))
        node.get_logger().info(
            f'rgbd camera (seed {camera_seed}) at ({x:.3f}, {y:.3f}, {z:.3f}), {tilt:.1f} deg off '
            f"vertical; depth noise {'on' if depth_noise else 'off'} (seed {noise_seed}); board "
            f"{self.board.squares[0]}x{self.board.squares[1]} {'shown' if board else 'hidden'}")

    def on_reset(self) -> None:
        """After every world reset (under the world lock): the rebuilt world gets the board."""
        self.board.add(self._world.client)

    def publish(self, stamp) -> None:
        """Render the world now (under the world lock) and publish the frame stamped `stamp`."""
        frame = self.camera.render(self._world.client, self._world.body, self.board)
        depth = self.camera.depth_mm(frame.depth)
        info = camera_info_msg(self.camera.K, WIDTH, HEIGHT, stamp, COLOUR_FRAME)
        self._colour_pub.publish(rgb_to_image(self.camera.colour_reading(frame.colour), stamp,
                                              COLOUR_FRAME))
        self._colour_info_pub.publish(info)
        self._depth_pub.publish(depth_to_image(depth, stamp, COLOUR_FRAME))
        self._depth_info_pub.publish(info)
        self._mask_pub.publish(mask_to_image(frame.mask, stamp, COLOUR_FRAME))

    def _publish_pose(self) -> None:
        info = self.camera.info()
        msg = PoseStamped()
        msg.header.stamp = self._node.get_clock().now().to_msg()
        msg.header.frame_id = TABLE_FRAME
        msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = info['position']
        o = msg.pose.orientation
        o.x, o.y, o.z, o.w = info['quaternion']
        self._pose_pub.publish(msg)

    def _on_board(self, request, response):
        with self._lock:
            self.board.show(request.data)
        response.success = True
        response.message = 'board shown' if request.data else 'board hidden'
        self._node.get_logger().info(f'/sim/board: {response.message}')
        return response
