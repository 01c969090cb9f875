"""The bag files of push_planner.recording without ROS nodes: definitions, writing, reading."""
import pytest
import yaml

from push_planner.recording.bag import BagWriter, Topic, read_decoded, read_messages, summary
from push_planner.recording.msgdefs import field_types, message_definition, split_type


def test_field_types_skip_primitives_constants_and_resolve_package():
    text = 'uint8 A=1\nstd_msgs/Header header\nPoint[] pts  # c\nfloat64[9] k\nstring<=5 s\nPose p\n'
    assert field_types(text, 'geometry_msgs') == ['std_msgs/Header', 'geometry_msgs/Point', 'geometry_msgs/Pose']


def test_definition_holds_each_dependency_once(tmp_path):
    for pkg, name, text in [('a', 'Outer', 'b/Inner x\nInner2 y\nb/Inner z\n'),
                            ('b', 'Inner', 'float64 v\n'), ('a', 'Inner2', 'b/Inner w\n')]:
        (tmp_path / pkg / 'msg').mkdir(parents=True, exist_ok=True)
        (tmp_path / pkg / 'msg' / f'{name}.msg').write_text(text)
    text = message_definition('a/msg/Outer', [tmp_path])
    assert text.count('MSG: b/Inner\n') == 1 and text.count('MSG: a/Inner2\n') == 1
    with pytest.raises(FileNotFoundError):
        message_definition('a/msg/Missing', [tmp_path])
    with pytest.raises(ValueError):
        split_type('nope')


def test_round_trip_counts_types_and_decoding(tmp_path):
    from geometry_msgs.msg import PoseStamped
    from push_msgs.msg import ObjectState
    from rclpy.serialization import serialize_message, deserialize_message
    state = ObjectState(valid=True, area=0.004)
    state.contour = [state.vcom] * 3
    pose = PoseStamped()
    pose.header.frame_id = 'table'
    with BagWriter(tmp_path / 'b') as bag:
        bag.add_topic(Topic('/push/object_state', 'push_msgs/msg/ObjectState'))
        bag.add_topic(Topic('/sim/object_pose', 'geometry_msgs/msg/PoseStamped'))
        for k in range(5):
            bag.write('/push/object_state', serialize_message(state), 1000 + k)
        bag.write('/sim/object_pose', serialize_message(pose), 999)
    assert summary(tmp_path / 'b') == {'/push/object_state': ('push_msgs/msg/ObjectState', 5),
                                       '/sim/object_pose': ('geometry_msgs/msg/PoseStamped', 1)}
    meta = yaml.safe_load((tmp_path / 'b' / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['message_count'] == 6 and meta['duration']['nanoseconds'] == 5
    msgs = list(read_messages(tmp_path / 'b'))
    assert [m.log_time_ns for m in msgs] == [999, 1000, 1001, 1002, 1003, 1004]
    assert deserialize_message(msgs[1].data, ObjectState) == state
    decoded = list(read_decoded(tmp_path / 'b', topics=['/push/object_state']))
    assert decoded[0][3].area == pytest.approx(0.004) and len(decoded[0][3].contour) == 3
    assert decoded[0][3].header.frame_id == ''
