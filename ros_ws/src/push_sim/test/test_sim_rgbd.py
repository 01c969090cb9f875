"""The sim node with `camera:=rgbd` over DDS: the RealSense-like topics, no /push/mask, the board switch."""
import os
import signal
import subprocess
import time

import cv2
import numpy as np
import pytest
import rclpy
from geometry_msgs.msg import PoseStamped
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image
from std_srvs.srv import SetBool

from push_msgs.msg import PushCommand, PushResult
from push_perception import charuco_frame
from push_perception.command_id import CommandIds
from push_perception.ros_io import image_to_depth, image_to_mask, image_to_rgb
from ros_helpers import sim_command, sim_env

DOMAIN_ID, BAD_PARAMETER_DOMAIN_ID = 218, 219
pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
CAMERA = '/camera/camera/'
IMAGES = {'colour': CAMERA + 'color/image_raw', 'depth': CAMERA + 'aligned_depth_to_color/image_raw',
          'mask': '/sim/mask', 'push_mask': '/push/mask'}
INFOS = {'colour_info': CAMERA + 'color/camera_info',
         'depth_info': CAMERA + 'aligned_depth_to_color/camera_info'}


def _env(domain_id: int) -> dict:
    return {**os.environ, **sim_env(), 'ROS_DOMAIN_ID': str(domain_id),
            'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST', 'PYTHONUNBUFFERED': '1'}


def _stop(proc: subprocess.Popen) -> str:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    return proc.stdout.read()


class Probe(Node):
    """Records the camera topics, by name, and sends pushes."""

    def __init__(self, executor, context):
        super().__init__('rgbd_probe', context=context)
        self.executor_ = executor
        executor.add_node(self)
        self.got = {name: [] for name in (*IMAGES, *INFOS, 'pose', 'results')}
        for name, topic in IMAGES.items():
            self.create_subscription(Image, topic, self.got[name].append, RELIABLE)
        for name, topic in INFOS.items():
            self.create_subscription(CameraInfo, topic, self.got[name].append, RELIABLE)
        self.create_subscription(PoseStamped, '/sim/camera_pose', self.got['pose'].append, LATCHED)
        self.create_subscription(PushResult, '/push/result', self.got['results'].append, RELIABLE)
        self.commands = self.create_publisher(PushCommand, '/push/command', RELIABLE)
        self.ids = CommandIds()

    def spin_until(self, predicate, timeout: float) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end and not predicate():
            self.executor_.spin_once(timeout_sec=0.05)
        return bool(predicate())

    def frame(self, name: str, stamp) -> Image | None:
        return next((m for m in self.got[name] if m.header.stamp == stamp), None)

    def frame_after(self, name: str, t_ns: int, timeout: float = 20.0) -> Image:
        def later():
            return next((m for m in self.got[name] if _ns(m.header.stamp) > t_ns), None)
        assert self.spin_until(later, timeout), f'no {name} frame after {t_ns}'
        return later()

    def set_board(self, shown: bool):
        client = self.create_client(SetBool, '/sim/board')
        try:
            assert client.wait_for_service(timeout_sec=20.0)
            future = client.call_async(SetBool.Request(data=shown))
            assert self.spin_until(future.done, 20.0), '/sim/board did not answer'
            return future.result()
        finally:
            self.destroy_client(client)


def _ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


@pytest.fixture(scope='module')
def sim():
    cmd = sim_command('camera:=rgbd', 'mode:=fast', 'mask_rate:=4.0', 'initial_x:=0.2',
                      'initial_y:=0.25')
    proc = subprocess.Popen(cmd.split(), env=_env(DOMAIN_ID), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=DOMAIN_ID)
    executor = SingleThreadedExecutor(context=context)
    probe = Probe(executor, context)
    try:
        assert probe.spin_until(lambda: probe.got['colour'] and probe.got['pose'], 60.0), \
            'no colour frame or camera pose from the sim'
        yield probe
    finally:
        probe.destroy_node()
        executor.shutdown()
        rclpy.shutdown(context=context)
        print(_stop(proc)[-3000:])


def _corners(colour: Image) -> int:
    board = cv2.aruco.CharucoBoard(
        charuco_frame.SQUARES, charuco_frame.SQUARE_LENGTH, charuco_frame.MARKER_LENGTH,
        cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, charuco_frame.DICTIONARY)))
    grey = cv2.cvtColor(image_to_rgb(colour), cv2.COLOR_RGB2GRAY)
    _, ids, _, _ = cv2.aruco.CharucoDetector(board).detectBoard(grey)
    return 0 if ids is None else len(ids)


def test_camera_topics_instead_of_the_mask(sim):
    probe = sim
    assert probe.spin_until(lambda: all(probe.got[n] for n in ('depth', 'mask', *INFOS)), 20.0)
    colour = probe.got['colour'][-1]
    assert (colour.encoding, colour.width, colour.height, colour.step) == ('rgb8', 640, 480, 1920)
    assert colour.header.frame_id == 'camera_color_optical_frame'
    assert probe.spin_until(lambda: probe.frame('depth', colour.header.stamp)
                            and probe.frame('mask', colour.header.stamp)
                            and probe.frame('colour_info', colour.header.stamp), 10.0)
    depth = probe.frame('depth', colour.header.stamp)
    assert (depth.encoding, depth.step, depth.header.frame_id) == \
        ('16UC1', 1280, 'camera_color_optical_frame')
    mm = image_to_depth(depth)
    assert 1150 < np.median(mm[mm > 0]) < 1350 and 0 < (mm == 0).mean() < 0.05
    mask = image_to_mask(probe.frame('mask', colour.header.stamp))
    assert set(np.unique(mask)) == {0, 255} and 1000 < (mask > 0).sum() < 10000
    for name in INFOS:
        info = probe.got[name][-1]
        assert (info.width, info.height, info.header.frame_id) == \
            (640, 480, 'camera_color_optical_frame')
        assert info.k[0] == pytest.approx(615.0) and info.k[4] == pytest.approx(615.0)
    # the object pixels of the mask are where the true pose and K put the object (0.2, 0.25)
    pose = probe.got['pose'][-1]
    assert pose.header.frame_id == 'table' and pose.pose.position.z == pytest.approx(1.25, abs=0.04)
    q = pose.pose.orientation
    x, y, z, w = q.x, q.y, q.z, q.w
    rotation = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    p = pose.pose.position
    uv = np.asarray(info.k).reshape(3, 3) @ (rotation.T @ (np.array([0.2, 0.25, 0.0])
                                                            - [p.x, p.y, p.z]))
    v, u = np.nonzero(mask)
    assert np.hypot(u.mean() - uv[0] / uv[2], v.mean() - uv[1] / uv[2]) < 25   # within 5 cm
    for topic in (*IMAGES.values(), *INFOS.values()):
        for publisher in probe.get_publishers_info_by_topic(topic):
            assert publisher.qos_profile.reliability == ReliabilityPolicy.RELIABLE, topic
    assert probe.count_publishers('/push/mask') == 0
    assert probe.count_publishers('/push/camera_info') == 0
    assert probe.count_publishers('/push/camera_pose') == 0
    assert not probe.got['push_mask']


def test_a_push_result_names_a_camera_frame(sim):
    probe = sim
    msg = PushCommand(id=probe.ids.next(), speed=0.0)
    msg.header.frame_id = 'table'
    msg.header.stamp = probe.get_clock().now().to_msg()
    msg.start.x, msg.start.y, msg.end.x, msg.end.y = -0.3, -0.3, -0.25, -0.3
    probe.commands.publish(msg)
    assert probe.spin_until(lambda: any(r.id == msg.id for r in probe.got['results']), 30.0)
    result = next(r for r in probe.got['results'] if r.id == msg.id)
    assert result.status == PushResult.EXECUTED, result.reason
    assert probe.spin_until(lambda: probe.frame('colour', result.mask_stamp)
                            and probe.frame('mask', result.mask_stamp), 10.0)
    assert not probe.got['push_mask']


def test_the_board_service_hides_and_shows_the_board(sim):
    probe = sim
    now = probe.get_clock().now().nanoseconds
    assert _corners(probe.frame_after('colour', now)) >= 70        # the object hides a few
    response = probe.set_board(False)
    assert response.success and response.message == 'board hidden'
    assert _corners(probe.frame_after('colour', probe.get_clock().now().nanoseconds)) == 0
    response = probe.set_board(True)
    assert response.success and response.message == 'board shown'
    assert _corners(probe.frame_after('colour', probe.get_clock().now().nanoseconds)) >= 70


def test_an_unknown_camera_is_refused_with_the_reason():
    proc = subprocess.Popen(sim_command('camera:=stereo', 'mode:=fast').split(),
                            env=_env(BAD_PARAMETER_DOMAIN_ID), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        proc.wait(timeout=60)
    finally:
        output = _stop(proc)
    assert proc.returncode != 0
    assert "camera must be one of mask, rgbd, got 'stereo'" in output
