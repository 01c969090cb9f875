"""The object as a node sees it through the driver contract: camera model and masks paired with states.

Subscribes /push/camera_info, the latched /push/camera_pose, /push/mask and /push/object_state,
keeps the camera model and a FrameBuffer of (mask, object state) pairs matched by stamp. All
updates happen under `lock` (a threading.Condition, notified after each), then `on_update` runs.
"""
from __future__ import annotations

import threading
import time
from typing import Callable

from geometry_msgs.msg import PoseStamped
from push_msgs.msg import ObjectState
from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, Image

from push_perception.ros_io import CameraTracker, image_to_mask, stamp_ns, state_from_msg
from push_planner.planning.frames import FrameBuffer
from push_perception.qos import LATCHED, RELIABLE, SENSOR_DATA


class Observations:
    def __init__(self, node: Node, plane_height: float, buffer_size: int,
                 lock: threading.Condition | None = None, on_update: Callable[[], None] | None = None):
        self._node = node
        self._cameras = CameraTracker(plane_height)
        self.lock = lock or threading.Condition()
        self._on_update = on_update or (lambda: None)
        self.frames = FrameBuffer(buffer_size)
        self.camera = None
        self.last_mask_time = time.monotonic()   # when the last /push/mask arrived (monotonic s)
        node.create_subscription(Image, '/push/mask', self._on_mask, SENSOR_DATA)
        node.create_subscription(ObjectState, '/push/object_state', self._on_state, RELIABLE)
        node.create_subscription(CameraInfo, '/push/camera_info', self._on_info, SENSOR_DATA)
        node.create_subscription(PoseStamped, '/push/camera_pose', self._on_camera_pose, LATCHED)

    def _on_info(self, msg: CameraInfo) -> None:
        self._camera_changed(self._cameras.update_info(msg))

    def _on_camera_pose(self, msg: PoseStamped) -> None:
        self._camera_changed(self._cameras.update_pose(msg))

    def _camera_changed(self, problem: str) -> None:
        if problem:
            self._node.get_logger().warning(problem)
        elif self._cameras.model is not None:
            self._changed(lambda: setattr(self, 'camera', self._cameras.model))

    def _on_mask(self, msg: Image) -> None:
        try:
            mask = image_to_mask(msg)
        except ValueError as err:
            self._node.get_logger().warning(f'mask ignored: {err}')
            return
        self.last_mask_time = time.monotonic()
        self._changed(lambda: self.frames.add_mask(stamp_ns(msg.header.stamp), mask))

    def _on_state(self, msg: ObjectState) -> None:
        state = state_from_msg(msg)
        self._changed(lambda: self.frames.add_state(stamp_ns(msg.header.stamp), state))

    def _changed(self, update: Callable[[], None]) -> None:
        with self.lock:
            update()
            self.lock.notify_all()
        self._on_update()
