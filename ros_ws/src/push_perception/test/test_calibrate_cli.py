"""The `calibrate` command over DDS: a rendered board, depth and CameraInfo published on
realsense2_camera's topics give a calibration file near the truth (exit 0); no board in view or
no images give exit 1 with the reason."""
import math
import os
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import rclpy
from sensor_msgs.msg import CameraInfo, Image

from push_perception import calibration_file, charuco_frame
from push_perception.calibrate_node import COLOR_TOPIC, DEPTH_TOPIC, INFO_TOPIC
from push_perception.ros_io import camera_info_msg, rgb_to_image
from test_base_fit import SIM_BASE, base_points_of, touched_corners
from test_charuco_calibration import K, BoardScene, depth_frame, look_down

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]
PKG_DIR = pathlib.Path(__file__).resolve().parents[1]
T_TRUE = look_down(0.02, -0.015, 1.22, 2.0, -1.5, 8.0)


def depth_msg(mm: np.ndarray, stamp) -> Image:
    msg = Image()
    msg.header.stamp = stamp
    msg.header.frame_id = 'camera_color_optical_frame'
    msg.height, msg.width = mm.shape
    msg.encoding, msg.is_bigendian, msg.step = '16UC1', 0, 2 * mm.shape[1]
    msg.data = np.ascontiguousarray(mm, dtype='<u2').tobytes()
    return msg


@pytest.fixture(scope='module')
def rendered(tmp_path_factory):
    scene = BoardScene(tmp_path_factory.mktemp('board'))
    try:
        rgb, depth = scene.render(T_TRUE)
    finally:
        scene.close()
    rng = np.random.default_rng(0)
    return rgb, [depth_frame(depth, rng) for _ in range(3)]


def run_cli(domain_id: int, args, publish=None, timeout: float = 60.0):
    """Run the command (its own ROS domain); meanwhile a test node publishes `publish` =
    (rgb, [depth frames]) on the camera topics at 10 Hz. Returns (exit code, output)."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1',
               PYTHONPATH=f"{PKG_DIR}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    env.pop('ROS_LOCALHOST_ONLY', None)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    node = rclpy.create_node('calibrate_cli_test', context=context)
    pubs = [node.create_publisher(Image, COLOR_TOPIC, 10), node.create_publisher(Image, DEPTH_TOPIC, 10),
            node.create_publisher(CameraInfo, INFO_TOPIC, 10)]
    proc = subprocess.Popen([sys.executable, '-m', 'push_perception.calibrate_node', *args], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + timeout
        frame = 0
        while proc.poll() is None and time.monotonic() < deadline:
            if publish is not None:
                stamp = node.get_clock().now().to_msg()
                rgb, depths = publish
                pubs[0].publish(rgb_to_image(rgb, stamp, 'camera_color_optical_frame'))
                pubs[1].publish(depth_msg(depths[frame % len(depths)], stamp))
                pubs[2].publish(camera_info_msg(K, rgb.shape[1], rgb.shape[0], stamp,
                                                'camera_color_optical_frame'))
                frame += 1
            time.sleep(0.1)
        assert proc.poll() is not None, 'calibrate did not exit'
        return proc.returncode, proc.stdout.read()
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        node.destroy_node()
        context.try_shutdown()


def test_calibrate_writes_the_pose_and_the_robot_base(tmp_path, rendered):
    table = touched_corners()
    points = tmp_path / 'touched.yaml'
    rows = [f'  - {{base: {base_points_of(SIM_BASE, table[i]).tolist()}, corner: {c}}}'
            for i, c in enumerate((0, 8, 54))]
    rows += [f'  - {{base: {base_points_of(SIM_BASE, table[i]).tolist()}, table: {table[i].tolist()}}}'
             for i in (3, 4)]
    points.write_text('points:\n' + '\n'.join(rows) + '\n')
    out = tmp_path / 'calib' / 'table.yaml'
    code, output = run_cli(220, ['--out', str(out), '--timeout', '30', '--frames', '3',
                                 '--base-points', str(points), '--ros-args', '--log-level', 'warn'],
                           publish=rendered)
    assert code == 0, output
    assert 'camera_optical in table: position' in output and 'reprojection RMS' in output
    assert f'wrote {out}' in output and 'robot base in table (rigid fit of 5 points)' in output
    data = calibration_file.load_calibration(out)
    T = calibration_file.pose_matrix(data['camera_pose']['position'], data['camera_pose']['orientation'])
    assert np.linalg.norm(T[:3, 3] - T_TRUE[:3, 3]) < 0.005
    dR = T[:3, :3] @ T_TRUE[:3, :3].T
    assert math.degrees(math.acos(min(1.0, (np.trace(dR) - 1) / 2))) < 0.3
    assert data['table_plane']['offset'] == pytest.approx(T_TRUE[2, 3], abs=0.003)
    assert data['quality']['corners'] >= 30 and data['quality']['reprojection_rms_px'] < 0.5
    base = calibration_file.pose_matrix(data['robot_base']['position'], data['robot_base']['orientation'])
    assert np.allclose(base, SIM_BASE, atol=1e-6)
    assert data['robot_base']['rms_m'] < 1e-6 and data['robot_base']['points'] == 5
    assert data['board']['squares'] == list(charuco_frame.SQUARES)


def test_no_board_in_view_exits_1_with_the_reason(tmp_path, rendered):
    rgb, depths = rendered
    out = tmp_path / 'table.yaml'
    code, output = run_cli(221, ['--out', str(out), '--timeout', '30', '--frames', '2'],
                           publish=(np.full_like(rgb, 140), depths))
    assert code == 1, output
    assert 'calibrate: error: no ChArUco board found' in output
    assert not out.exists()


def test_no_images_exits_1_naming_what_is_missing(tmp_path):
    out = tmp_path / 'table.yaml'
    code, output = run_cli(222, ['--out', str(out), '--timeout', '2'])
    assert code == 1, output
    assert f'no images after 2 s: missing colour image on {COLOR_TOPIC}' in output
    assert INFO_TOPIC in output and not out.exists()


def test_a_bad_command_line_exits_2(tmp_path):
    code, output = run_cli(222, ['--out', str(tmp_path / 'x.yaml'), '--dictionary', 'DICT_NONE'])
    assert code == 2 and "unknown ArUco dictionary 'DICT_NONE'" in output
    code, output = run_cli(222, ['--out', str(tmp_path / 'x.yaml'), '--outt', 'y'])
    assert code == 2 and 'unrecognized arguments' in output
