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


def _episode_bag(path, pushes: int = 3) -> None:
    """A bag as the graph would record it: camera, masks, a goal, pushes with statuses and RGB."""
    import numpy as np
    from geometry_msgs.msg import PointStamped, PoseStamped
    from push_msgs.msg import PlannerStatus, PushCommand, PushResult
    from rclpy.serialization import serialize_message
    from push_perception.ros_io import camera_info_msg, mask_to_image, rgb_to_image
    from builtin_interfaces.msg import Time
    K = [[500.0, 0.0, 127.5], [0.0, 500.0, 127.5], [0.0, 0.0, 1.0]]
    pose = PoseStamped()
    pose.header.frame_id = 'table'
    pose.pose.position.z, pose.pose.orientation.x, pose.pose.orientation.w = 1.5, 1.0, 0.0
    goal = PoseStamped()
    goal.header.frame_id = 'table'
    goal.pose.position.x, goal.pose.orientation.z, goal.pose.orientation.w = 0.05, 0.5 ** 0.5, 0.5 ** 0.5
    topics = {'/push/camera_pose': pose, '/push/camera_info': camera_info_msg(K, 256, 256, Time()),
              '/push/goal': goal}
    t = [0]

    def put(bag, topic, msg):
        bag.add_topic(Topic(topic, f'{type(msg).__module__.split(".")[0]}/msg/{type(msg).__name__}'))
        bag.write(topic, serialize_message(msg), t[0])
        t[0] += 1

    def mask(k):
        m = np.zeros((256, 256), np.uint8)
        m[100:140, 100 + 3 * k:150 + 3 * k] = 255
        return mask_to_image(m, Time(sec=k))

    with BagWriter(path) as bag:
        put(bag, '/push/mask', mask(0))
        for topic, msg in topics.items():
            put(bag, topic, msg)
        for k in range(pushes):
            put(bag, '/push/status', PlannerStatus(stage=1, step=k, position_error=0.1 - 0.01 * k))
            put(bag, '/push/pcom', PointStamped())
            put(bag, '/push/command', PushCommand(id=k))
            put(bag, '/sim/scene_image', rgb_to_image(np.full((24, 32, 3), 40 * k, np.uint8), Time()))
            put(bag, '/push/result', PushResult(id=k))
            put(bag, '/push/mask', mask(k + 1))


def test_render_bag_draws_a_frame_per_push_with_the_scene_beside(tmp_path):
    from PIL import Image
    from push_planner.demo.render_bag import episode_from_bag, main
    _episode_bag(tmp_path / 'ep')
    episode = episode_from_bag(tmp_path / 'ep')
    assert [int(s.scene[0, 0, 0]) for s in episode.trace.steps] == [0, 40, 80]   # during each push
    assert main([str(tmp_path / 'ep'), '--out', str(tmp_path / 'out' / 'ep')]) == 0
    gif = Image.open(tmp_path / 'out' / 'ep.gif')
    assert gif.n_frames == 4 and gif.width > 1.8 * gif.height        # mask view and RGB view
    assert (tmp_path / 'out' / 'ep.png').stat().st_size > 0
    assert main([str(tmp_path / 'missing')]) == 1


def test_recorder_and_replay_qos_follow_the_publishers():
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from push_perception.qos import LATCHED, RELIABLE
    from push_planner.recording.recorder import qos_yaml, subscription_qos, wanted
    from push_planner.recording.replay import publisher_qos, schedule
    best_effort = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
    assert subscription_qos([LATCHED]).durability == DurabilityPolicy.TRANSIENT_LOCAL
    mixed = subscription_qos([RELIABLE, best_effort, LATCHED])
    assert (mixed.reliability, mixed.durability) == (ReliabilityPolicy.BEST_EFFORT,
                                                     DurabilityPolicy.VOLATILE)
    text = qos_yaml([LATCHED])
    assert yaml.safe_load(text)[0]['durability'] == int(DurabilityPolicy.TRANSIENT_LOCAL)
    replayed = publisher_qos(text)
    assert (replayed.durability, replayed.reliability) == (DurabilityPolicy.TRANSIENT_LOCAL,
                                                           ReliabilityPolicy.RELIABLE)
    assert publisher_qos(qos_yaml([best_effort])).reliability == ReliabilityPolicy.BEST_EFFORT
    assert wanted('/push/mask', ['/push/*']) and not wanted('/rosout', ['/push/*', '/joint_states'])
    assert schedule([5_000_000_000, 5_500_000_000, 7_000_000_000], 2.0) == [0.0, 0.25, 1.0]
    with pytest.raises(ValueError):
        schedule([1], 0.0)


def test_replay_leaves_out_topics_of_unknown_types_and_sends_the_rest(tmp_path, capsys):
    import rclpy
    from geometry_msgs.msg import PointStamped
    from rclpy.serialization import serialize_message
    from push_planner.recording.replay import replay
    with BagWriter(tmp_path / 'b', definition=lambda _type: 'float64 x\n') as bag:
        bag.add_topic(Topic('/other/thing', 'nopkg/msg/Nope'))
        bag.add_topic(Topic('/push/pcom', 'geometry_msgs/msg/PointStamped'))
        bag.write('/other/thing', b'\x00\x01\x00\x00', 0)
        for k in range(3):
            bag.write('/push/pcom', serialize_message(PointStamped()), k * 1000)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=143)
    node = rclpy.create_node('replay_test', context=context)
    try:
        assert replay(node, tmp_path / 'b', rate=10.0, wait=0.0) == {'/push/pcom': 3}
    finally:
        node.destroy_node()
        context.try_shutdown()
    assert 'nopkg/msg/Nope' in capsys.readouterr().err


@pytest.mark.parametrize('argv, message', [(['--rate', '0'], '--rate must be positive'),
                                           (['--delay', '-1'], '--delay must not be negative')])
def test_replay_refuses_a_bad_rate_or_delay(tmp_path, argv, message, capsys):
    from push_planner.recording.replay import main
    with pytest.raises(SystemExit):
        main([str(tmp_path / 'missing'), *argv])
    assert message in capsys.readouterr().err
