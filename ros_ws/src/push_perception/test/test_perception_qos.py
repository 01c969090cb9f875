"""REP 2003 over DDS: perception hears a best-effort camera driver (sensor-data subscriptions)."""
import os
import pathlib
import signal
import subprocess
import sys
import time

import pytest
import rclpy
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped
from push_msgs.msg import ObjectState
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image

from perception_synthetic import K, L_SHAPE, camera, place, polygon_mask
from push_perception.qos import LATCHED, RELIABLE
from push_perception.ros_io import camera_info_msg, mask_to_image

DOMAIN_ID = 124
PKG_DIR = pathlib.Path(__file__).resolve().parents[1]
BEST_EFFORT = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)


@pytest.mark.ros
@pytest.mark.timeout(90)
def test_best_effort_masks_give_object_states():
    env = dict(os.environ, ROS_DOMAIN_ID=str(DOMAIN_ID), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONPATH=f"{PKG_DIR}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    proc = subprocess.Popen([sys.executable, '-m', 'push_perception.perception_node'], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=DOMAIN_ID)
    node = rclpy.create_node('best_effort_driver', context=ctx)
    executor = rclpy.executors.SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    try:
        states = []
        node.create_subscription(ObjectState, '/push/object_state', states.append, RELIABLE)
        mask_pub = node.create_publisher(Image, '/push/mask', BEST_EFFORT)
        info_pub = node.create_publisher(CameraInfo, '/push/camera_info', BEST_EFFORT)
        pose_pub = node.create_publisher(PoseStamped, '/push/camera_pose', LATCHED)
        pose = PoseStamped()
        pose.header.frame_id = 'table'
        pose.pose.position.z = 1.5
        pose.pose.orientation.x, pose.pose.orientation.w = 1.0, 0.0
        pose_pub.publish(pose)
        mask = mask_to_image(polygon_mask(camera(), place(L_SHAPE, 0.04, -0.03, 0.6)), Time())
        info = camera_info_msg(K, 256, 256, Time())
        deadline, sec = time.monotonic() + 60, 0
        while time.monotonic() < deadline and not any(s.valid for s in states):
            sec += 1
            info_pub.publish(info)
            mask.header.stamp = Time(sec=sec)
            mask_pub.publish(mask)
            end = time.monotonic() + 0.3
            while time.monotonic() < end:
                executor.spin_once(timeout_sec=0.05)
        valid = [s for s in states if s.valid]
        assert valid, f'no valid object state from best-effort masks; got {[s.reason for s in states]}'
        assert valid[0].blob_count == 1 and valid[0].header.frame_id == 'table'
        subs = node.get_subscriptions_info_by_topic('/push/mask')
        assert [s.qos_profile.reliability for s in subs] == [ReliabilityPolicy.BEST_EFFORT]
        assert proc.poll() is None, 'perception node died'
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)
        proc.send_signal(signal.SIGINT)          # as Ctrl-C; the suite's usual stop, with its fallback
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
