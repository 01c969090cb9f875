import pathlib, sys, time
sys.path.insert(0, str(pathlib.Path(__file__).parents[1] / 'scratch'))

import pytest
from support.processes import Processes, output_of, stop
from bag import read_messages, summary

HERE = pathlib.Path(__file__).parents[1] / 'scratch'
DOMAIN = 141
INPUTS = ['/push/mask', '/push/camera_info', '/push/camera_pose']
pytestmark = [pytest.mark.ros, pytest.mark.domain(DOMAIN)]


def states_by_stamp(states) -> dict:
    """{stamp: set of the valid states' contents} (decoded: CDR padding bytes may differ)."""
    out = {}
    for s in states:
        if s.valid:
            key = (s.header.stamp.sec, s.header.stamp.nanosec)
            out.setdefault(key, set()).add((
                s.header.frame_id, s.blob_count, s.vcom.x, s.vcom.y, s.vcom_u, s.vcom_v, s.area,
                tuple((p.x, p.y, p.z) for p in s.contour), tuple((n.x, n.y, n.z) for n in s.normals)))
    return out


def test_replay_into_perception_gives_the_recorded_object_states(tmp_path, ros_node):
    from push_msgs.msg import ObjectState, PushCommand, PushResult
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rclpy.serialization import deserialize_message
    from conftest import spin_until
    reliable = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    bag = tmp_path / 'episode'
    with Processes(DOMAIN) as procs:
        rec = procs.start([sys.executable, str(HERE / 'recorder.py'), '-o', str(bag), '--topics', *INPUTS,
                           '/push/object_state'])
        procs.start(['ros2', 'run', 'push_sim', 'sim', '--ros-args', '-p', 'mode:=fast'])
        perception = procs.start(['ros2', 'run', 'push_perception', 'perception'])
        results = []
        ros_node.create_subscription(PushResult, '/push/result', results.append, reliable)
        states = []
        ros_node.create_subscription(ObjectState, '/push/object_state', states.append, reliable)
        pub = ros_node.create_publisher(PushCommand, '/push/command', reliable)
        assert spin_until(ros_node, lambda: any(s.valid for s in states) and pub.get_subscription_count(), 60)
        for k, (x0, x1) in enumerate([(-0.15, -0.02), (-0.15, 0.0)]):
            cmd = PushCommand(id=k)
            cmd.start.x, cmd.end.x = x0, x1
            pub.publish(cmd)
            assert spin_until(ros_node, lambda: len(results) > k, 60)
        spin_until(ros_node, lambda: False, 1.5)
        assert stop(rec) == 0, output_of(rec)
        stop(perception)
    recorded = states_by_stamp(deserialize_message(m.data, ObjectState)
                               for m in read_messages(bag, ['/push/object_state']))
    assert len(recorded) >= 3                      # the start and one per push
    replayed = []
    with Processes(DOMAIN) as procs:
        procs.start(['ros2', 'run', 'push_perception', 'perception'])
        from rclpy.node import Node
        sub = ros_node.create_subscription(ObjectState, '/push/object_state',
                                           lambda m: replayed.append(m), reliable, raw=False)
        time.sleep(0.1)
        rp = procs.start([sys.executable, str(HERE / 'replay.py'), str(bag), '--rate', '4',
                          '--topics', *INPUTS, '--wait', '10'])
        assert spin_until(ros_node, lambda: rp.poll() is not None, 60), output_of(rp)
        spin_until(ros_node, lambda: False, 1.0)
        assert rp.returncode == 0, output_of(rp)
    got = states_by_stamp(replayed)
    assert got == recorded
