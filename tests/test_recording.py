"""Recording and replay over DDS: `ros2 run push_planner record` keeps every message of every
topic type, and a replayed recording gives perception's recorded object states back."""
import json
import pathlib
import sys

import pytest
from conftest import spin_until
from rclpy.qos import QoSProfile, ReliabilityPolicy

from push_planner.recording.bag import read_decoded, read_messages, summary
from support.processes import Processes, output_of, stop
from support.topic_script import TOPICS

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
INPUTS = ['/push/mask', '/push/camera_info', '/push/camera_pose']
pytestmark = [pytest.mark.ros, pytest.mark.timeout(200), pytest.mark.spread]   # a domain per test


def _record_topic_script(procs, bag, seconds: int):
    """(recorder process, messages sent per topic): `record` running while the topic script ran."""
    rec = procs.start(['ros2', 'run', 'push_planner', 'record', '-o', str(bag)])
    script = procs.run([sys.executable, '-m', 'support.topic_script', '--seconds', str(seconds)],
                       timeout=60, cwd=str(pathlib.Path(__file__).parent))
    assert script.returncode == 0, script.stderr
    return rec, json.loads(script.stdout.strip().splitlines()[-1])


@pytest.mark.domain(140)
def test_every_topic_is_recorded_with_its_type_and_exact_count(tmp_path):
    bag = tmp_path / 'bag'
    with Processes(140) as procs:
        rec, sent = _record_topic_script(procs, bag, 4)
        assert stop(rec) == 0, output_of(rec)
    expected = {topic: (f'{cls.__module__.split(".")[0]}/msg/{cls.__name__}', sent[topic])
                for topic, (cls, _qos, _rate) in TOPICS.items()}
    assert summary(bag) == expected
    assert sent['/joint_states'] >= 120 and sent['/push/camera_pose'] == 1
    # every message decodes from the definitions stored in the file alone (no ROS packages)
    decoded = list(read_decoded(bag, topics=['/push/object_state', '/push/status']))
    assert len(decoded) == sent['/push/object_state'] + sent['/push/status']
    assert all(m.header.frame_id == 'table' for _t, _type, _time, m in decoded)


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


def record_pushes(bag, ros_node) -> None:
    """The sim (fast) and perception, two pushes, recorded: the inputs and the object states."""
    from push_msgs.msg import ObjectState, PushCommand, PushResult
    results, states = [], []
    ros_node.create_subscription(PushResult, '/push/result', results.append, RELIABLE)
    ros_node.create_subscription(ObjectState, '/push/object_state', states.append, RELIABLE)
    pub = ros_node.create_publisher(PushCommand, '/push/command', RELIABLE)
    with Processes(141) as procs:
        rec = procs.start(['ros2', 'run', 'push_planner', 'record', '-o', str(bag), '--topics',
                           *INPUTS, '/push/object_state'])
        procs.start(['ros2', 'run', 'push_sim', 'sim', '--ros-args', '-p', 'mode:=fast'])
        procs.start(['ros2', 'run', 'push_perception', 'perception'])
        # Ready when perception has a state out, the sim takes commands and the recorder has
        # subscribed to what it records (beside this node on the states, beside perception on the
        # masks): under load its discovery can lag the pushes, which then go unrecorded.
        assert spin_until(ros_node, lambda: any(s.valid for s in states)
                          and pub.get_subscription_count() > 0
                          and ros_node.count_subscribers('/push/object_state') >= 2
                          and ros_node.count_subscribers('/push/mask') >= 2, 60)
        # The masks are best effort and each stamp's goes out again at 2 Hz: before every push
        # let the current one be republished twice, so the recorder, matched by now, holds it.
        for k, end_x in enumerate((-0.02, 0.0)):
            spin_until(ros_node, lambda: False, 1.2)
            cmd = PushCommand(id=k + 1)
            cmd.header.frame_id = 'table'                  # drivers refuse unstamped commands
            cmd.header.stamp = ros_node.get_clock().now().to_msg()
            cmd.start.x, cmd.end.x = -0.15, end_x
            pub.publish(cmd)
            assert spin_until(ros_node, lambda: len(results) > k, 60)
        spin_until(ros_node, lambda: False, 1.5)           # the masks after the last push
        assert stop(rec) == 0, output_of(rec)


@pytest.mark.domain(141)
def test_replay_into_perception_gives_the_recorded_object_states(tmp_path, ros_node):
    from push_msgs.msg import ObjectState
    from rclpy.serialization import deserialize_message
    bag = tmp_path / 'episode'
    record_pushes(bag, ros_node)
    from sensor_msgs.msg import Image
    # The recorder subscribes to a topic once discovery shows it (as rosbag2 does), so the sim's
    # first mask may go by before it; perception's state for that mask is recorded all the same.
    # Replay can only give back the states of the masks the bag holds.
    masks = {(i.header.stamp.sec, i.header.stamp.nanosec) for i in
             (deserialize_message(m.data, Image) for m in read_messages(bag, ['/push/mask']))}
    recorded = {stamp: value for stamp, value in states_by_stamp(
        deserialize_message(m.data, ObjectState)
        for m in read_messages(bag, ['/push/object_state'])).items() if stamp in masks}
    assert len(recorded) >= 3                           # the start's and one per push
    replayed = []
    ros_node.create_subscription(ObjectState, '/push/object_state', replayed.append, RELIABLE)
    with Processes(141) as procs:
        procs.start(['ros2', 'run', 'push_perception', 'perception'])
        assert spin_until(ros_node, lambda: ros_node.count_publishers('/push/object_state') > 0, 30)
        spin_until(ros_node, lambda: False, 2.0)            # its writer matches our reader (slow when loaded)
        replay = procs.start(['ros2', 'run', 'push_planner', 'replay', str(bag), '--rate', '4',
                              '--topics', *INPUTS, '--wait', '10', '--delay', '3'])
        assert spin_until(ros_node, lambda: replay.poll() is not None, 60), output_of(replay)
        spin_until(ros_node, lambda: False, 1.0)
        assert replay.returncode == 0, output_of(replay)
    # The sim publishes a mask and its camera_info at once, and the recorder subscribes to each
    # topic as discovery shows it, so the bag may hold a first mask or two before the camera model;
    # replayed, perception rightly refuses those (one more may race its camera_info across
    # topics). Every other recorded state comes back exactly.
    seen, before_camera = set(), 0
    for m in read_messages(bag, INPUTS):
        if m.topic == '/push/mask':
            before_camera += not {'/push/camera_info', '/push/camera_pose'} <= seen
        else:
            seen.add(m.topic)
    early = [s for s in replayed if s.reason.startswith('no camera_info')]
    measured = states_by_stamp(s for s in replayed if not s.reason.startswith('no camera_info'))
    info = (len(replayed), set(s.reason for s in replayed), output_of(replay))
    missing = set(recorded) - set(measured)
    assert len(missing) <= len(early) <= before_camera + 1 and set(measured) <= set(recorded), info
    assert all(recorded[stamp] == value for stamp, value in measured.items()), info


@pytest.mark.domain(142)
def test_a_burst_of_ctrl_c_still_closes_the_bag(tmp_path):
    """`ros2 run` hands the group's Ctrl-C on, and users press it twice: none of the signals after
    the first may cut the bag short."""
    import os
    import signal
    import time
    bag = tmp_path / 'bag'
    with Processes(142) as procs:
        rec, _sent = _record_topic_script(procs, bag, 2)
        for _ in range(30):
            os.killpg(rec.pid, signal.SIGINT)
            time.sleep(0.005)
        assert stop(rec) == 0, output_of(rec)
    assert (bag / 'metadata.yaml').exists() and summary(bag)
