"""The arm's newest joint positions from /joint_states, taken when the driver asks for them.

ur_robot_driver publishes /joint_states at its controllers' rate (500 Hz on an e-Series), while the
driver needs the joints only when it plans a push. A subscription that an executor serves costs a
wake-up and a callback per message; this one sits on a hidden node of its own (no parameter
services, no /rosout) that no executor spins: its reader keeps the newest message (KEEP_LAST 1),
and `latest()` takes it, as the executor itself would (`Subscription.handle.take_message`).
"""
from __future__ import annotations

import threading
from typing import Callable

import numpy as np
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from push_ur.kinematics import JOINT_NAMES
from push_ur.trajectory_msg import joints_by_name

NODE_NAME = '_push_ur_joint_states'      # hidden: a leading underscore (ros2 node list --all shows it)
NEWEST = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)   # matches either publisher


class JointReader:
    def __init__(self, context, tf_prefix: str, on_bad: Callable[[list], None]):
        """on_bad(names) is called (by latest()) for a newest message without the 6 joints."""
        self._tf_prefix, self._on_bad = tf_prefix, on_bad
        self._lock = threading.Lock()
        self._joints: np.ndarray | None = None
        self._node = rclpy.create_node(NODE_NAME, context=context, start_parameter_services=False,
                                       enable_rosout=False)
        self._sub = self._node.create_subscription(JointState, '/joint_states', lambda _msg: None, NEWEST)

    def latest(self) -> np.ndarray | None:
        """The 6 joint positions of the newest valid /joint_states (rad), None before the first."""
        with self._lock:
            newest = None
            with self._sub.handle:
                while (taken := self._sub.handle.take_message(JointState, False)) is not None:
                    newest = taken[0]
            if newest is not None:
                q = joints_by_name(newest.name, newest.position, JOINT_NAMES, self._tf_prefix)
                if q is None:
                    self._on_bad(list(newest.name))
                else:
                    self._joints = q
            return self._joints

    def close(self) -> None:
        self._node.destroy_node()
