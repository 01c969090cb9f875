"""Every push_msgs type crosses a process boundary over DDS unchanged."""
import sys

import pytest
from conftest import spin_until
from rclpy.qos import DurabilityPolicy, QoSProfile

from support.processes import Processes
from support.sample_messages import ground_truth_response, sample_messages, sample_reset_request

DOMAIN = 11
pytestmark = [pytest.mark.ros, pytest.mark.domain(DOMAIN)]


@pytest.fixture(scope='module')
def peer():
    with Processes(DOMAIN) as procs:
        proc = procs.start([sys.executable, '-m', 'support.msg_peer'], cwd=str(_tests_dir()))
        yield proc


def _tests_dir():
    import pathlib
    return pathlib.Path(__file__).parent


@pytest.mark.parametrize('name', sorted(sample_messages()))
def test_message_round_trip(peer, ros_node, name):
    expected = sample_messages()[name]
    received = []
    latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    ros_node.create_subscription(type(expected), f'/rt/{name}', received.append, latched)
    assert spin_until(ros_node, lambda: received, timeout=20.0), f'no {name} from the peer'
    assert received[0] == expected


def test_reset_service_round_trip(peer, ros_node):
    from push_msgs.srv import ResetEpisode
    client = ros_node.create_client(ResetEpisode, '/rt/reset')
    assert spin_until(ros_node, client.service_is_ready, timeout=20.0)
    future = client.call_async(sample_reset_request())
    assert spin_until(ros_node, future.done, timeout=10.0)
    response = future.result()
    assert response.success and response.object_name == 'l_block'
    assert response.message == 'seed=42 pcom=[0.01, -0.005] randomize=True'
    assert (response.pose.position.x, response.pose.position.y) == (0.05, -0.02)


def test_ground_truth_service_round_trip(peer, ros_node):
    from push_msgs.srv import GetGroundTruth
    client = ros_node.create_client(GetGroundTruth, '/rt/ground_truth')
    assert spin_until(ros_node, client.service_is_ready, timeout=20.0)
    future = client.call_async(GetGroundTruth.Request())
    assert spin_until(ros_node, future.done, timeout=10.0)
    assert future.result() == ground_truth_response()
