"""The perception node over DDS: good masks give the expected state; bad ones an invalid state with a reason."""
import os
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import rclpy
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped
from push_msgs.msg import ObjectState
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image

from perception_synthetic import K, L_SHAPE, SQUARE, camera, centroid, place, polygon_mask
from push_perception.ros_io import camera_info_msg, mask_to_image

DOMAIN_ID = 162
PKG_DIR = pathlib.Path(__file__).resolve().parents[1]
LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL, reliability=ReliabilityPolicy.RELIABLE)


@pytest.fixture
def node_process():
    env = dict(os.environ, ROS_DOMAIN_ID=str(DOMAIN_ID),
               PYTHONPATH=f"{PKG_DIR}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    # An integer for a double parameter is taken; a string for one is refused (default kept).
    proc = subprocess.Popen([sys.executable, '-m', 'push_perception.perception_node', '--ros-args',
                             '-p', 'warn_throttle_s:=2', '-p', 'normal_smoothing:=bogus'], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        yield proc
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.fixture
def ros_node():
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=DOMAIN_ID)
    node = rclpy.create_node('perception_test', context=ctx)
    executor = rclpy.executors.SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    try:
        yield node, executor
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)


@pytest.mark.ros
@pytest.mark.timeout(60)
def test_node_measures_good_masks_and_rejects_bad_ones(node_process, ros_node):
    node, executor = ros_node
    states = {}
    node.create_subscription(ObjectState, '/push/object_state',
                             lambda m: states.setdefault(m.header.stamp.sec, m), 10)
    mask_pub = node.create_publisher(Image, '/push/mask', 10)
    info_pub = node.create_publisher(CameraInfo, '/push/camera_info', 10)
    pose_pub = node.create_publisher(PoseStamped, '/push/camera_pose', LATCHED)

    def spin_until(cond, timeout):
        end = time.monotonic() + timeout
        while time.monotonic() < end and not cond():
            executor.spin_once(timeout_sec=0.05)
        return cond()

    def ask(mask_msg, sec, timeout=5.0):
        """Publish a mask stamped `sec` (again every 0.5 s) until its state arrives."""
        mask_msg.header.stamp = Time(sec=sec)
        last = 0.0
        end = time.monotonic() + timeout
        while sec not in states and time.monotonic() < end:
            if time.monotonic() - last > 0.5:
                mask_pub.publish(mask_msg)
                last = time.monotonic()
            executor.spin_once(timeout_sec=0.05)
        assert sec in states, f'no ObjectState for the mask stamped {sec}'
        return states[sec]

    assert spin_until(lambda: mask_pub.get_subscription_count() > 0 and
                      node.count_publishers('/push/object_state') > 0, 20.0), 'perception node did not come up'
    cam = camera()
    poly = place(L_SHAPE, 0.04, -0.03, 0.6)
    good = mask_to_image(polygon_mask(cam, poly), Time())

    early = ask(good, 1)
    assert not early.valid and 'camera_info' in early.reason and 'camera_pose' in early.reason

    pose = PoseStamped()
    pose.header.frame_id = 'table'
    pose.pose.position.z = 1.5
    pose.pose.orientation.x, pose.pose.orientation.w = 1.0, 0.0
    pose_pub.publish(pose)
    info = camera_info_msg(K, 256, 256, Time())
    sec = 2
    while True:                                   # the camera messages may arrive after a mask
        info_pub.publish(info)
        state = ask(good, sec)
        if state.valid or sec > 20:
            break
        sec += 1
    assert state.valid and state.reason == '' and state.blob_count == 1
    px = 1.48 / 500
    assert np.hypot(state.vcom.x - centroid(poly)[0], state.vcom.y - centroid(poly)[1]) < px
    assert len(state.contour) == len(state.normals) > 50 and state.header.frame_id == 'table'

    empty = ask(mask_to_image(np.zeros((256, 256), np.uint8), Time()), 100)
    assert not empty.valid and 'empty mask' in empty.reason and np.isnan(empty.vcom.x)
    two = polygon_mask(cam, place(SQUARE, -0.1, 0, 0)) | polygon_mask(cam, place(SQUARE, 0.1, 0, 0))
    blobs = ask(mask_to_image(two, Time()), 101)
    assert not blobs.valid and blobs.blob_count == 2 and '2 blobs' in blobs.reason
    rgb = mask_to_image(polygon_mask(cam, poly), Time())
    rgb.encoding = 'rgb8'
    bad_enc = ask(rgb, 102)
    assert not bad_enc.valid and 'mono8' in bad_enc.reason
    small = ask(mask_to_image(np.zeros((100, 100), np.uint8), Time()), 103)
    assert not small.valid and '100x100' in small.reason

    again = ask(good, 104)
    assert again.valid and abs(again.vcom.x - state.vcom.x) < 1e-9
    assert node_process.poll() is None, 'perception node died'
    node_process.send_signal(signal.SIGINT)      # as Ctrl-C; the suite's usual stop, with its fallback
    try:
        out = node_process.communicate(timeout=10)[0]
    except subprocess.TimeoutExpired:
        node_process.kill()
        out = node_process.communicate()[0]
    assert "parameter 'normal_smoothing' takes a double, got string 'bogus': using the default 0.012" in out
