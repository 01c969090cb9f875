"""`ros2 param | service | action` and the topic QoS options behave like ros2cli's."""
import pathlib
import shutil
import signal
import sys
import time

import pytest
from conftest import spin_until

from support.processes import Processes, output_of, stop

DOMAIN = 120
pytestmark = [pytest.mark.ros, pytest.mark.domain(DOMAIN)]
TESTS = pathlib.Path(__file__).parent
ROS2 = shutil.which('ros2')


@pytest.fixture(scope='module')
def procs():
    with Processes(DOMAIN) as p:
        yield p


@pytest.fixture(scope='module')
def peer(procs):
    proc = procs.start([sys.executable, '-m', 'support.cli_peer'], cwd=str(TESTS))
    deadline = time.monotonic() + 40
    while time.monotonic() < deadline:
        if '/cli_peer' in procs.run([ROS2, 'node', 'list']).stdout.splitlines():
            return proc
    pytest.fail(f'cli_peer did not come up: {output_of(proc)}')


def ros2(procs, *argv, timeout=40.0):
    return procs.run([ROS2, *argv], timeout=timeout)


def ros2_until(procs, predicate, *argv, timeout=40.0):
    """Run `ros2 argv` until predicate(its stdout) holds (discovery may lag on a loaded machine)."""
    deadline = time.monotonic() + timeout
    while True:
        result = ros2(procs, *argv)
        if predicate(result.stdout) or time.monotonic() > deadline:
            return result


def test_param_list_get_dump(procs, peer):
    listing = ros2(procs, 'param', 'list', '/cli_peer', '--param-type')
    assert listing.returncode == 0, listing.stderr
    assert '  candidates (type: integer)' in listing.stdout.splitlines()
    assert '  gains.weights (type: double array)' in listing.stdout.splitlines()
    everything = ros2_until(procs, lambda out: '/cli_peer:' in out, 'param', 'list')
    assert '/cli_peer:\n  candidates\n  gains.weights\n  model_path\n' in everything.stdout
    assert ros2(procs, 'param', 'get', '/cli_peer', 'model_path').stdout == 'String value is: models/ppe.pt\n'
    assert ros2(procs, 'param', 'get', '/cli_peer', 'nothing').stdout == 'Parameter not set.\n'
    dump = ros2(procs, 'param', 'dump', '/cli_peer')
    assert dump.stdout.startswith('/cli_peer:\n  ros__parameters:\n')
    assert '    gains:\n      weights:\n      - 0.5\n      - 1.5\n' in dump.stdout


def test_param_set_applies_or_reports_the_reason(procs, peer):
    ok = ros2(procs, 'param', 'set', '/cli_peer', 'candidates', '100')
    assert ok.stdout == 'Set parameter successful\n', ok.stderr
    assert ros2(procs, 'param', 'get', 'cli_peer', 'candidates').stdout == 'Integer value is: 100\n'
    bad = ros2(procs, 'param', 'set', '/cli_peer', 'candidates', '0')
    assert bad.stderr == 'Setting parameter failed: candidates must be an integer >= 1\n'
    read_only = ros2(procs, 'param', 'set', '/cli_peer', 'model_path', 'x.pt')
    assert read_only.stderr.startswith('Setting parameter failed: ')
    assert 'read-only' in read_only.stderr
    assert ros2(procs, 'param', 'get', '/cli_peer', 'candidates', '--hide-type').stdout == '100\n'


def test_param_of_an_unknown_node_fails(procs):
    result = ros2(procs, 'param', 'get', '/no_such_node', 'x', '--timeout', '1')
    assert result.returncode == 1 and 'Node not found' in result.stderr


def test_service_list_type_call(procs, peer):
    listing = ros2_until(procs, lambda out: '/cli/reset [' in out, 'service', 'list', '-t')
    assert '/cli/reset [push_msgs/srv/ResetEpisode]' in listing.stdout.splitlines()
    assert '/cli_peer/set_parameters [rcl_interfaces/srv/SetParameters]' in listing.stdout.splitlines()
    assert not any('/_action/' in line for line in listing.stdout.splitlines())   # hidden
    assert ros2(procs, 'service', 'type', '/cli/reset').stdout == 'push_msgs/srv/ResetEpisode\n'
    call = ros2(procs, 'service', 'call', '/cli/reset', 'push_msgs/srv/ResetEpisode',
                '{object_name: l_block, seed: 3}')
    assert call.returncode == 0, call.stderr
    assert "requester: making request: push_msgs.srv.ResetEpisode_Request(object_name='l_block'" in call.stdout
    assert "response:\npush_msgs.srv.ResetEpisode_Response(success=True, message='reset l_block seed=3'" \
        in call.stdout


def test_action_list_info_send_goal_with_feedback(procs, peer):
    listed = ros2_until(procs, lambda out: '/cli/push_to_pose [' in out, 'action', 'list', '-t')
    assert '/cli/push_to_pose [push_msgs/action/PushToPose]' in listed.stdout.splitlines()
    info = ros2_until(procs, lambda out: 'servers: 1' in out, 'action', 'info', '/cli/push_to_pose')
    assert info.stdout == 'Action: /cli/push_to_pose\nAction clients: 0\nAction servers: 1\n    /cli_peer\n'
    sent = ros2(procs, 'action', 'send_goal', '/cli/push_to_pose', 'push_msgs/action/PushToPose',
                '{target: {pose: {position: {x: 0.25}}}}', '--feedback')
    assert sent.returncode == 0, sent.stderr
    # three feedbacks are sent; the first may go out before the server has matched our reader
    assert 1 <= sent.stdout.count('Feedback:\n    stage: 1\nstep: ') <= 3, sent.stdout
    assert 'Feedback:\n    stage: 1\nstep: 3\n' in sent.stdout
    assert 'Result:\n    outcome: 1\ncause: 0\nreason: \'\'\nposition_error: 0.25\n' in sent.stdout
    assert sent.stdout.rstrip().endswith('Goal finished with status: SUCCEEDED')


def test_action_send_goal_ctrl_c_cancels(procs, peer):
    proc = procs.start([ROS2, 'action', 'send_goal', '/cli/push_to_pose', 'push_msgs/action/PushToPose',
                        '{yaw_tolerance: -1.0}'])
    seen = ''
    deadline = time.monotonic() + 40
    while 'Goal accepted with ID' not in seen and time.monotonic() < deadline:
        seen += proc.stdout.readline()
    assert 'Goal accepted with ID' in seen
    proc.send_signal(signal.SIGINT)
    code = proc.wait(timeout=20)
    out = output_of(proc)
    assert code == 0 and out.endswith('Canceling goal...\nGoal canceled.\n'), f'exit {code}:\n{seen}{out}'


def test_pub_rate_beside_times(procs, ros_node):
    from std_msgs.msg import String
    stamps = []
    ros_node.create_subscription(String, '/rt/rated', lambda _m: stamps.append(time.monotonic()), 10)
    pub = procs.start([ROS2, 'topic', 'pub', '-r', '10', '-t', '5', '/rt/rated', 'std_msgs/msg/String',
                       '{data: hi}'])
    assert spin_until(ros_node, lambda: pub.poll() is not None and len(stamps) >= 5, timeout=40)
    assert len(stamps) == 5
    assert 0.3 < stamps[-1] - stamps[0] < 0.8     # 4 periods of 0.1 s


def test_qos_options_reach_the_endpoints(procs, ros_node):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String
    ros_node.create_publisher(String, '/rt/qos_echo', QoSProfile(depth=10))        # reliable
    echo = procs.start([ROS2, 'topic', 'echo', '/rt/qos_echo', 'std_msgs/msg/String',
                        '--qos-reliability', 'best_effort'])
    pub = procs.start([ROS2, 'topic', 'pub', '/rt/qos_pub', 'std_msgs/msg/String', '{data: kept}',
                       '--qos-durability', 'transient_local', '--qos-reliability', 'reliable'])

    def endpoints():
        subs = ros_node.get_subscriptions_info_by_topic('/rt/qos_echo')
        pubs = ros_node.get_publishers_info_by_topic('/rt/qos_pub')
        return subs and pubs and (subs[0].qos_profile, pubs[0].qos_profile)

    assert spin_until(ros_node, endpoints, timeout=40)
    sub_qos, pub_qos = endpoints()
    assert sub_qos.reliability == ReliabilityPolicy.BEST_EFFORT
    assert pub_qos.durability == DurabilityPolicy.TRANSIENT_LOCAL
    late = ros2(procs, 'topic', 'echo', '--once', '/rt/qos_pub', '--field', 'data')
    assert late.stdout == 'kept\n---\n'
    stop(echo)
    stop(pub)


@pytest.mark.parametrize('argv, code, message', [
    (['param', 'set', '/cli_peer', 'candidates'], 2, 'required: value'),
    (['topic', 'pub', '-r', '0', '/x', 'std_msgs/msg/String'], 1, 'rate must be greater than zero'),
    (['topic', 'echo', '/x', '--qos-reliability', 'sometimes'], 2, "invalid choice: 'sometimes'"),
    (['service', 'call', '/x', 'push_msgs/srv/Nope'], 1, 'The passed service type is invalid'),
    (['action', 'send_goal', '/x', 'push_msgs/action/Nope'], 1, 'The passed action type is invalid'),
])
def test_bad_usage_fails_with_message(procs, argv, code, message):
    result = ros2(procs, *argv)
    assert result.returncode == code
    assert message in result.stderr
