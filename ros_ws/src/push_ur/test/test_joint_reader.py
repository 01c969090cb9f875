"""JointReader: the newest /joint_states, taken on demand by a node that no executor spins."""
import time

import numpy as np
import pytest
import rclpy
from sensor_msgs.msg import JointState

from push_ur.joint_reader import NODE_NAME, JointReader
from push_ur.kinematics import JOINT_NAMES

DOMAIN_ID = 147
pytestmark = pytest.mark.ros


def _state(offset: float, names=JOINT_NAMES) -> JointState:
    return JointState(name=list(reversed(names)), position=[offset + k for k in reversed(range(len(names)))])


def test_latest_is_the_newest_valid_message_and_a_bad_one_is_reported():
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=DOMAIN_ID)
    bad = []
    reader = JointReader(context, '', bad.append)
    arm = rclpy.create_node('fake_arm', context=context)
    pub = arm.create_publisher(JointState, '/joint_states', 10)
    try:
        assert reader.latest() is None
        deadline = time.monotonic() + 20.0
        while pub.get_subscription_count() < 1 and time.monotonic() < deadline:
            time.sleep(0.05)
        for offset in (0.0, 10.0, 20.0):
            pub.publish(_state(offset))
        time.sleep(0.5)
        assert np.allclose(reader.latest(), 20.0 + np.arange(6))      # by name, the newest
        assert np.allclose(reader.latest(), 20.0 + np.arange(6))      # kept while none is newer
        pub.publish(_state(30.0, names=['a', 'b']))
        time.sleep(0.5)
        assert np.allclose(reader.latest(), 20.0 + np.arange(6)) and bad == [['b', 'a']]
        assert NODE_NAME in arm.get_node_names()
    finally:
        arm.destroy_node()
        reader.close()
        rclpy.shutdown(context=context)
