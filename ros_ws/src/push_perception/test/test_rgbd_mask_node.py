"""The rgbd_mask node over DDS: synthetic colour + depth + camera_info on realsense2_camera's topics
give the object's mask (stamp, encoding, IoU), the camera model, the latched camera pose from the
calibration file and the height; every refused frame puts its reason on /push/rgbd_status."""
import os
import pathlib
import sys
import time

import numpy as np
import pytest
import rclpy
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Float64, String

from push_perception import bench_rgbd as syn
from push_perception.calibration_file import quaternion_from_matrix, save_calibration
from push_perception.qos import LATCHED, RELIABLE
from push_perception.ros_io import camera_info_msg, image_to_mask, rgb_to_image

REPO = pathlib.Path(__file__).resolve().parents[4]
sys.path.insert(0, str(REPO / 'tests'))
from support.processes import Processes  # noqa: E402

PKG_DIR = pathlib.Path(__file__).resolve().parents[1]
POSE = syn.tilted_pose(5.0, 30.0, 0.68)
COLOUR_TOPIC = '/camera/camera/color/image_raw'
DEPTH_TOPIC = '/camera/camera/aligned_depth_to_color/image_raw'
INFO_TOPIC = '/camera/camera/color/camera_info'

pytestmark = [pytest.mark.ros]


def depth_image(mm: np.ndarray, frame_id: str = 'camera_color_optical_frame') -> Image:
    msg = Image()
    msg.header.frame_id = frame_id
    msg.height, msg.width = mm.shape
    msg.encoding, msg.is_bigendian, msg.step = '16UC1', 0, 2 * mm.shape[1]
    msg.data = np.ascontiguousarray(mm, dtype='<u2').tobytes()
    return msg


@pytest.fixture(scope='module')
def frames():
    """Colour and 16UC1 depth messages of: one object (two noise draws), that object and a larger
    one, the empty table; and the exact masks."""
    rng = np.random.default_rng(21)
    obj = syn.box(-0.08, 0.03, 0.4, 0.09, 0.05, 0.04, rgb=(200, 60, 40))
    other = syn.box(0.14, -0.06, -0.3, 0.12, 0.07, 0.05, rgb=(40, 90, 180))
    one = syn.render(POSE, [obj], rng)
    two = syn.render(POSE, [obj, other], rng)
    empty = syn.render(POSE, [], rng)

    def msgs(frame, n=1):
        return [(rgb_to_image(frame.color, Time(), 'camera_color_optical_frame'),
                 depth_image(syn.sensor_depth(frame.depth, rng))) for _ in range(n)]
    return {'one': msgs(one, 2), 'two': msgs(two, 2), 'empty': msgs(empty)[0],
            'one_mask': one.mask(), 'two_mask_first': two.mask(0), 'height': obj.z1}


def write_calibration(path: pathlib.Path) -> None:
    R, t = POSE[:3, :3], POSE[:3, 3]
    save_calibration(path, POSE, (R[2], t[2]))     # the table z = 0 in the camera frame: n.p + d


class Peer:
    """The test's node: publishes the camera's topics, collects what rgbd_mask publishes."""

    def __init__(self, domain_id: int):
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain_id)
        self.node = rclpy.create_node('rgbd_mask_test', context=self.ctx)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        self.masks, self.infos, self.heights, self.poses, self.status = {}, {}, [], [], []
        n = self.node
        n.create_subscription(Image, '/push/mask',
                              lambda m: self.masks.setdefault(m.header.stamp.sec, m), RELIABLE)
        n.create_subscription(CameraInfo, '/push/camera_info',
                              lambda m: self.infos.setdefault(m.header.stamp.sec, m), RELIABLE)
        n.create_subscription(Float64, '/push/object_height',
                              lambda m: self.heights.append(m.data), RELIABLE)
        n.create_subscription(PoseStamped, '/push/camera_pose', self.poses.append, LATCHED)
        n.create_subscription(String, '/push/rgbd_status',
                              lambda m: self.status.append(m.data), RELIABLE)
        self.colour_pub = n.create_publisher(Image, COLOUR_TOPIC, RELIABLE)
        self.depth_pub = n.create_publisher(Image, DEPTH_TOPIC, RELIABLE)
        self.info_pub = n.create_publisher(CameraInfo, INFO_TOPIC, RELIABLE)
        self.info = camera_info_msg(syn.K, syn.WIDTH, syn.HEIGHT, Time(), 'camera_color_optical_frame')

    def spin_until(self, cond, timeout: float) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end and not cond():
            self.executor.spin_once(timeout_sec=0.05)
        return bool(cond())

    def statuses(self, sec: int) -> list:
        prefix = f'{sec}.000000000: '
        return [s[len(prefix):] for s in self.status if s.startswith(prefix)]

    def send(self, colour: Image, depth: Image, sec: int, timeout: float = 20.0) -> str:
        """Publish the frame stamped `sec` (again every 0.5 s) until its mask or status comes;
        returns the status text ('' for a mask without warnings)."""
        colour.header.stamp = depth.header.stamp = self.info.header.stamp = Time(sec=sec)
        last = -10.0
        end = time.monotonic() + timeout
        while time.monotonic() < end and sec not in self.masks and not self.statuses(sec):
            if time.monotonic() - last > 0.5:
                self.info_pub.publish(self.info)
                self.colour_pub.publish(colour)
                self.depth_pub.publish(depth)
                last = time.monotonic()
            self.executor.spin_once(timeout_sec=0.05)
        assert sec in self.masks or self.statuses(sec), f'nothing came for the frame stamped {sec}'
        self.spin_until(lambda: False, 0.3)            # the status of a mask with warnings
        return '\n'.join(dict.fromkeys(self.statuses(sec)))   # a frame sent again is refused again

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.ctx)


@pytest.fixture
def procs_env(monkeypatch):
    """Discovery on this host only, and PYTHONPATH with this source tree first (for
    `python -m push_perception.rgbd_mask_node` without a build)."""
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    paths = (str(PKG_DIR), os.environ.get('PYTHONPATH'))
    monkeypatch.setenv('PYTHONPATH', os.pathsep.join(p for p in paths if p))


def start(procs: Processes, log: pathlib.Path, *params: str):
    """rgbd_mask with `params` (name:=value), its output in `log`."""
    args = [sys.executable, '-m', 'push_perception.rgbd_mask_node', '--ros-args']
    for p in params:
        args += ['-p', p]
    return procs.start(args, log=log)


@pytest.mark.timeout(180)
def test_masks_camera_model_pose_height_and_every_refusal(frames, tmp_path, procs_env):
    calibration = tmp_path / 'calibration.yaml'
    write_calibration(calibration)
    with Processes(215) as procs:
        log = tmp_path / 'rgbd_mask.log'
        proc = start(procs, log, f'calibration:={calibration}', 'max_rate:=0', 'reliable_input:=true')
        peer = Peer(215)
        try:
            assert peer.spin_until(lambda: min(p.get_subscription_count() for p in
                                               (peer.colour_pub, peer.depth_pub, peer.info_pub)) > 0,
                                   30.0), 'rgbd_mask did not come up'
            peer.info_pub.publish(peer.info)               # the camera model before the first frame
            peer.spin_until(lambda: False, 0.5)
            (c1, d1), (c2, d2) = frames['one']
            assert peer.send(c1, d1, 1) == 'waiting for a second frame to check that the scene is still'
            assert peer.send(c2, d2, 2) == ''
            mask_msg = peer.masks[2]
            assert mask_msg.encoding == 'mono8' and mask_msg.step == mask_msg.width == syn.WIDTH
            assert mask_msg.header.stamp.sec == 2 and mask_msg.header.stamp.nanosec == 0
            mask = image_to_mask(mask_msg)
            assert set(np.unique(mask)) == {0, 255} and syn.iou(mask, frames['one_mask']) >= 0.95
            info = peer.infos[2]
            assert peer.spin_until(lambda: 1 in peer.infos, 2.0)   # the model comes without a mask too
            assert list(info.d) == [0.0] * 5 and np.allclose(info.k, syn.K.ravel())
            assert (info.width, info.height) == (syn.WIDTH, syn.HEIGHT)
            assert peer.heights and abs(peer.heights[-1] - frames['height']) < 0.005
            assert peer.spin_until(lambda: peer.poses, 5.0), 'no latched /push/camera_pose'
            pose = peer.poses[-1]
            assert pose.header.frame_id == 'table'
            p, q = pose.pose.position, pose.pose.orientation
            assert np.allclose([p.x, p.y, p.z], POSE[:3, 3], atol=1e-9)
            assert np.allclose([q.x, q.y, q.z, q.w], quaternion_from_matrix(POSE), atol=1e-9)

            bad = rgb_to_image(np.zeros((syn.HEIGHT, syn.WIDTH, 3), np.uint8), Time())
            bad.encoding = 'mono16'
            assert peer.send(bad, d2, 3).startswith("colour image refused: colour encoding must be one "
                                                    "of rgb8, bgr8, rgba8, bgra8, got 'mono16'")
            wrong = depth_image(np.zeros((syn.HEIGHT, syn.WIDTH), np.uint16))
            wrong.encoding = 'rgb8'
            assert "depth encoding must be 16UC1 (mm) or 32FC1 (m), got 'rgb8'" in peer.send(c2, wrong, 4)
            small = depth_image(np.full((240, 320), 650, np.uint16))
            assert peer.send(c2, small, 5) == ('image sizes disagree: colour 640x480, depth 320x240, '
                                               'camera info 640x480')
            zeros = depth_image(np.zeros((syn.HEIGHT, syn.WIDTH), np.uint16))
            assert peer.send(c2, zeros, 6) == 'depth image has no readings (all zero or NaN)'
            torn = depth_image(np.zeros((syn.HEIGHT, syn.WIDTH), np.uint16))
            torn.data = torn.data[:1000]
            assert 'cannot hold 1000 bytes' in peer.send(c2, torn, 7)
            empty_colour, empty_depth = frames['empty']
            assert peer.send(empty_colour, empty_depth, 8).startswith('no object on the table')

            (c3, d3), (c4, d4) = frames['two']
            assert peer.send(c3, d3, 9).startswith('scene not still')   # the last frame was empty
            warning = peer.send(c4, d4, 10)
            assert warning.startswith("warning: 2 blobs above the table: kept the one nearest the "
                                      "last mask's centroid")
            assert syn.iou(image_to_mask(peer.masks[10]), frames['two_mask_first']) >= 0.95
            assert proc.poll() is None, 'rgbd_mask died'
        finally:
            peer.close()
            print(log.read_text())                     # shown when the test fails
    out = log.read_text()
    assert 'camera pose from' in out and 'Traceback' not in out


@pytest.mark.timeout(120)
@pytest.mark.parametrize('domain, calibration, reason', [
    (216, None, 'no calibration: start with -p calibration:=FILE'),
    (217, 'camera_pose: {position: [0, 0, 1]}\n',
     "calibration refused: {path}: camera_pose: missing 'orientation'"),
])
def test_frames_without_a_usable_calibration_say_so(frames, tmp_path, procs_env, domain, calibration,
                                                    reason):
    params = ['min_height:=0.5']                    # over max_height: refused, the defaults used
    path = tmp_path / 'calibration.yaml'
    if calibration is not None:
        path.write_text(calibration)
        params.append(f'calibration:={path}')
    with Processes(domain) as procs:
        proc = start(procs, tmp_path / 'rgbd_mask.log', *params)
        peer = Peer(domain)
        try:
            assert peer.spin_until(lambda: peer.depth_pub.get_subscription_count() > 0, 30.0)
            colour, depth = frames['one'][0]
            assert peer.send(colour, depth, 1) == reason.format(path=path)
            assert not peer.poses and not peer.masks
            assert proc.poll() is None
        finally:
            peer.close()
    out = (tmp_path / 'rgbd_mask.log').read_text()
    assert 'segmentation parameters refused (need 0 <= min_height < max_height' in out
