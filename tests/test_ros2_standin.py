"""The `ros2` command behaves like ros2cli for the verbs the README uses."""
import os
import pathlib
import shutil
import signal
import sys
import time

import pytest
from conftest import spin_until
from rclpy.qos import DurabilityPolicy, QoSProfile

from support.processes import Processes, output_of, stop

DOMAIN = 12
pytestmark = [pytest.mark.ros, pytest.mark.domain(DOMAIN)]
TESTS = pathlib.Path(__file__).parent
ROS2 = shutil.which('ros2')

DEMO_EXE = """#!/bin/sh
echo "args: $*"
trap 'echo "got SIGINT"; exit 0' INT
if [ "$1" = wait ]; then echo ready; while true; do sleep 0.05; done; fi
exit 3
"""


@pytest.fixture
def demo_prefix(tmp_path, monkeypatch):
    """An ament prefix holding package `demo_pkg` with one executable `demo_exe`."""
    (tmp_path / 'share/ament_index/resource_index/packages').mkdir(parents=True)
    (tmp_path / 'share/ament_index/resource_index/packages/demo_pkg').write_text('')
    exe = tmp_path / 'lib/demo_pkg/demo_exe'
    exe.parent.mkdir(parents=True)
    exe.write_text(DEMO_EXE)
    exe.chmod(0o755)
    monkeypatch.setenv('AMENT_PREFIX_PATH', f"{tmp_path}{os.pathsep}{os.environ['AMENT_PREFIX_PATH']}")
    return tmp_path


@pytest.fixture
def procs():
    with Processes(DOMAIN) as p:
        yield p


@pytest.fixture
def peer(procs):
    return procs.start([sys.executable, '-m', 'support.msg_peer'], cwd=str(TESTS))


def test_run_passes_arguments_and_exit_code(procs, demo_prefix):
    result = procs.run([ROS2, 'run', 'demo_pkg', 'demo_exe', 'a', '--flag', '--ros-args', '-p', 'x:=1'])
    assert result.returncode == 3
    assert result.stdout.strip() == 'args: a --flag --ros-args -p x:=1'


def test_run_forwards_ctrl_c(procs, demo_prefix):
    proc = procs.start([ROS2, 'run', 'demo_pkg', 'demo_exe', 'wait'])
    deadline = time.monotonic() + 20
    line = ''
    while time.monotonic() < deadline and 'ready' not in line:
        line += proc.stdout.readline()
    assert 'ready' in line
    proc.send_signal(signal.SIGINT)          # to ros2 alone, not its process group
    assert proc.wait(timeout=10) == 0
    assert 'got SIGINT' in output_of(proc)


def test_pkg_executables_lists_demo(procs, demo_prefix):
    result = procs.run([ROS2, 'pkg', 'executables', 'demo_pkg'])
    assert result.returncode == 0 and result.stdout.strip() == 'demo_pkg demo_exe'


def test_echo_once_prints_ros2cli_yaml(procs, peer):
    result = procs.run([ROS2, 'topic', 'echo', '--once', '/rt/PushCommand'], timeout=40)
    assert result.returncode == 0, result.stderr
    assert result.stdout == (
        'header:\n  stamp:\n    sec: 12\n    nanosec: 345\n  frame_id: table\nid: 7\ngoal_id: 0\n'
        'start:\n  x: 0.1\n  y: -0.2\n  z: 0.0\nend:\n  x: 0.15\n  y: -0.18\n  z: 0.0\n'
        'speed: 0.05\n---\n')


def test_echo_field_and_truncation(procs, ros_node):
    from sensor_msgs.msg import Image
    latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pub = ros_node.create_publisher(Image, '/rt/long_image', latched)
    pub.publish(Image(height=1, width=200, encoding='mono8', step=200, data=bytes(range(200))))
    echo = procs.start([ROS2, 'topic', 'echo', '--once', '/rt/long_image', '--field', 'data'])
    assert spin_until(ros_node, lambda: echo.poll() is not None, timeout=40)
    # Before discovery has matched the publisher it warns, as ros2cli does, then waits for it.
    lines = [line for line in output_of(echo).splitlines()
             if line != 'WARNING: topic [/rt/long_image] does not appear to be published yet']
    assert lines[:3] == ['- 0', '- 1', '- 2']
    assert lines[127:] == ['- 127', "- '...'", '---']


def _until(procs, argv, predicate, timeout=30.0):
    """Run `ros2 argv` until predicate(result) holds (discovery takes a moment); the last result."""
    deadline = time.monotonic() + timeout
    while True:
        result = procs.run([ROS2, *argv])
        if predicate(result) or time.monotonic() > deadline:
            return result


def test_list_and_info_show_peer_topics(procs, peer):
    assert ROS2, 'ros2 is not on PATH: source env.sh'
    listing = _until(procs, ['topic', 'list', '-t'],
                     lambda r: '/rt/ObjectState [push_msgs/msg/ObjectState]' in r.stdout)
    assert '/rt/ObjectState [push_msgs/msg/ObjectState]' in listing.stdout
    info = _until(procs, ['topic', 'info', '/rt/PlannerStatus'],
                  lambda r: 'Publisher count: 1' in r.stdout)
    assert info.returncode == 0
    assert info.stdout.splitlines()[:2] == ['Type: push_msgs/msg/PlannerStatus', 'Publisher count: 1']
    nodes = _until(procs, ['node', 'list'], lambda r: '/msg_peer' in r.stdout.splitlines())
    assert '/msg_peer' in nodes.stdout.splitlines()


def test_pub_once_reaches_a_subscriber(procs, ros_node):
    from geometry_msgs.msg import PoseStamped
    received = []
    ros_node.create_subscription(PoseStamped, '/push/goal', received.append, 10)
    pub = procs.start([ROS2, 'topic', 'pub', '--once', '/push/goal', 'geometry_msgs/msg/PoseStamped',
                       '{header: {frame_id: table}, pose: {position: {x: 0.1, y: -0.05}, '
                       'orientation: {z: 0.7071068, w: 0.7071068}}}'])
    assert spin_until(ros_node, lambda: received and pub.poll() is not None, timeout=40)
    assert pub.returncode == 0
    msg = received[0]
    assert msg.header.frame_id == 'table'
    assert (msg.pose.position.x, msg.pose.position.y) == (0.1, -0.05)
    assert msg.pose.orientation.z == pytest.approx(0.7071068)


def test_hz_reports_a_rate(procs, ros_node):
    from std_msgs.msg import Empty
    pub = ros_node.create_publisher(Empty, '/rt/tick', 10)
    ros_node.create_timer(0.05, lambda: pub.publish(Empty()))
    hz = procs.start([ROS2, 'topic', 'hz', '/rt/tick'])
    spin_until(ros_node, lambda: False, timeout=6.0)
    stop(hz)
    rates = [float(line.split(':')[1]) for line in output_of(hz).splitlines()
             if line.startswith('average rate')]
    assert rates and 14.0 < rates[-1] < 26.0


def test_interface_show_expands_nested_types(procs):
    result = procs.run([ROS2, 'interface', 'show', 'push_msgs/msg/PushResult'])
    assert result.returncode == 0
    assert 'uint8 REJECTED=1' in result.stdout
    assert '\tbuiltin_interfaces/Time stamp' in result.stdout     # Header expanded one level


@pytest.mark.parametrize('argv, code, message', [
    (['bogus'], 2, "invalid choice: 'bogus'"),
    (['topic', 'echo'], 2, 'required: topic_name'),
    (['run', 'no_such_pkg', 'exe'], 1, "package 'no_such_pkg' not found"),
    (['run'], 2, 'required: package_name, executable_name'),
    (['topic', 'pub', '--once', '/x', 'nope/msg/Nothing', '{}'], 1, "'nope/msg/Nothing' is invalid"),
    (['topic', 'pub', '--once', '/x', 'std_msgs/msg/String', '{dat: 1}'], 1, "has no field 'dat'"),
    (['interface', 'show', 'push_msgs/msg/Nope'], 1, "unknown interface 'push_msgs/msg/Nope'"),
])
def test_bad_usage_fails_with_message(procs, argv, code, message):
    result = procs.run([ROS2, *argv])
    assert result.returncode == code
    assert message in result.stderr
