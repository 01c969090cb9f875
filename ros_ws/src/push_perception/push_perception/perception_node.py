"""Perception node: every /push/mask becomes a push_msgs/ObjectState on /push/object_state."""
import numpy as np
import rclpy
from geometry_msgs.msg import Point, PoseStamped, Vector3
from push_msgs.msg import ObjectState
from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, Image

from push_perception.contract import PLANE_HEIGHT, TABLE_FRAME
from push_perception.geometry import MaskState, mask_state
from push_perception.params import declare
from push_perception.qos import LATCHED, RELIABLE, SENSOR_DATA
from push_perception.ros_io import CameraTracker, image_to_mask
from push_perception.spin import spin_until_shutdown


def state_to_msg(state: MaskState, header) -> ObjectState:
    """An ObjectState in `table` with the stamp of the mask's header."""
    msg = ObjectState()
    msg.header.stamp = header.stamp
    msg.header.frame_id = TABLE_FRAME
    msg.valid, msg.reason, msg.blob_count = bool(state.valid), state.reason, int(state.blob_count)
    msg.vcom = Point(x=float(state.vcom[0]), y=float(state.vcom[1]), z=0.0)
    msg.vcom_u, msg.vcom_v = float(state.vcom_px[0]), float(state.vcom_px[1])
    msg.area = float(state.area)
    msg.contour = [Point(x=float(x), y=float(y), z=0.0) for x, y in state.contour]
    msg.normals = [Vector3(x=float(x), y=float(y), z=0.0) for x, y in state.normals]
    return msg


class Perception(Node):
    def __init__(self):
        super().__init__('perception')

        def param(name, default, description):
            return declare(self, name, default, description, read_only=True)

        self._cameras = CameraTracker(float(param('plane_height', PLANE_HEIGHT,
                                                  'table-plane height (m) that pixel rays meet')))
        self._min_blob = int(param('min_blob_area_px', 20, 'smaller components are noise (px)'))
        self._spacing = float(param('contour_spacing', 0.003, 'arc-length spacing of contour points (m)'))
        self._smoothing = float(param('normal_smoothing', 0.012, 'normals average tangents over +- this (m)'))
        self._blur = float(param('edge_blur_px', 0.5, 'Gaussian blur before tracing the outline (px)'))
        self._throttle = float(param('warn_throttle_s', 2.0, 'at most one rejection warning per period (s)'))
        self._camera = None
        self._pub = self.create_publisher(ObjectState, '/push/object_state', RELIABLE)
        self.create_subscription(Image, '/push/mask', self._on_mask, SENSOR_DATA)
        self.create_subscription(CameraInfo, '/push/camera_info', self._on_info, SENSOR_DATA)
        self.create_subscription(PoseStamped, '/push/camera_pose', self._on_pose, LATCHED)

    def _on_info(self, msg: CameraInfo) -> None:
        self._camera_changed(self._cameras.update_info(msg))

    def _on_pose(self, msg: PoseStamped) -> None:
        self._camera_changed(self._cameras.update_pose(msg))

    def _camera_changed(self, problem: str) -> None:
        if problem:
            self.get_logger().warning(problem, throttle_duration_sec=self._throttle)
            return
        camera = self._cameras.model
        if camera is not None and self._camera is None:
            p = camera.position
            self.get_logger().info(f'camera model ready: {camera.width}x{camera.height} px at '
                                   f'({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m')
        self._camera = camera

    def _on_mask(self, msg: Image) -> None:
        state = self._measure(msg)
        if not state.valid:
            self.get_logger().warning(f'mask rejected: {state.reason}', throttle_duration_sec=self._throttle)
        self._pub.publish(state_to_msg(state, msg.header))

    def _measure(self, msg: Image) -> MaskState:
        if self._camera is None:
            return MaskState(False, f'no {self._cameras.missing()} received yet', 0)
        try:
            mask = image_to_mask(msg)
        except ValueError as e:
            return MaskState(False, f'malformed mask: {e}', 0)
        if mask.shape != (self._camera.height, self._camera.width):
            return MaskState(False, f'mask is {mask.shape[1]}x{mask.shape[0]} px, camera_info says '
                                    f'{self._camera.width}x{self._camera.height}', 0)
        try:
            return mask_state(np.asarray(mask), self._camera, self._min_blob, self._spacing,
                              self._smoothing, self._blur)
        except (ValueError, ArithmeticError, np.linalg.LinAlgError) as e:   # a mask never ends the node
            return MaskState(False, f'mask not measurable: {type(e).__name__}: {e}', 0)


def main(args=None):
    rclpy.init(args=args)
    node = Perception()
    spin_until_shutdown(node)


if __name__ == '__main__':
    main()
