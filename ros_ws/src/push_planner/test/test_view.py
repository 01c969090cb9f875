"""The view's plain logic: messages -> Foxglove records -> an MCAP file, read back and decoded."""
import math

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, PointStamped, PoseStamped, PoseWithCovarianceStamped
from push_msgs.msg import ObjectState, PlannerStatus, PushCommand, PushResult
from sensor_msgs.msg import CameraInfo, Image, JointState
from visualization_msgs.msg import Marker, MarkerArray

from push_perception.ros_io import camera_info_msg, mask_to_image, stamp_ns
from push_planner.view import model, scene
from push_planner.view.health import Throttle, TopicWatch
from push_planner.view.mailbox import Mailbox
from push_planner.view.model import ViewModel
from push_planner.view.readback import counts, final_scene, read_view
from push_planner.view.render import render
from push_planner.view.sink import ViewSink

STAMP = Time(sec=100, nanosec=5)
T0 = 100 * 10**9


def _header(msg, frame='table'):
    msg.header.frame_id, msg.header.stamp = frame, STAMP
    return msg


def command(push_id=7, start=(-0.1, 0.02), end=(0.0, 0.05), goal_id=1):
    msg = _header(PushCommand())
    msg.id, msg.goal_id = push_id, goal_id
    msg.start, msg.end = Point(x=start[0], y=start[1]), Point(x=end[0], y=end[1])
    return msg


def covariance(sx, sy):
    msg = _header(PoseWithCovarianceStamped())
    msg.pose.pose.position.x, msg.pose.pose.position.y = 0.01, -0.02
    cov = [0.0] * 36
    cov[0], cov[7] = sx * sx, sy * sy
    msg.pose.covariance = cov
    return msg


def pcom(x, y):
    msg = _header(PointStamped())
    msg.point.x, msg.point.y = x, y
    return msg


def status(position=0.03, orientation=0.5, stage=2, reason=''):
    msg = _header(PlannerStatus())
    msg.goal_id, msg.stage, msg.step, msg.total_steps = 1, stage, 2, 5
    msg.position_error, msg.orientation_error, msg.reason = position, orientation, reason
    return msg


def object_state(contour):
    msg = _header(ObjectState())
    msg.valid = True
    msg.contour = [Point(x=x, y=y) for x, y in contour]
    return msg


def pose(x, y, yaw):
    msg = _header(PoseStamped())
    msg.pose.position.x, msg.pose.position.y = x, y
    msg.pose.orientation.z, msg.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return msg


def planner_markers():
    goal = Marker(ns='push', id=0, type=Marker.LINE_STRIP, action=Marker.ADD)
    goal.header.frame_id = 'table'
    goal.points = [Point(x=0.1, y=0.1), Point(x=0.12, y=0.1), Point(x=0.12, y=0.13), Point(x=0.1, y=0.1)]
    goal.scale.x = 0.002
    arrow = Marker(ns='push', id=3, type=Marker.ARROW, action=Marker.ADD)
    arrow.header.frame_id = 'table'
    arrow.points = [Point(x=-0.05, y=0.0), Point(x=0.0, y=0.0)]
    arrow.scale.x, arrow.scale.y, arrow.scale.z = 0.004, 0.008, 0.01
    gone = Marker(ns='push', id=2, action=Marker.DELETE)
    return MarkerArray(markers=[goal, arrow, gone])


def warnings(records):
    return [r.text for r in records if r.channel == model.LOG]


def test_arrow_runs_from_the_start_to_the_end_of_the_push():
    a = scene.arrow((0.1, 0.2), (0.1, 0.3), scene.COLOURS['push'])
    length, heading = scene.arrow_geometry((0.1, 0.2), (0.1, 0.3))
    assert length == pytest.approx(0.1) and heading == pytest.approx(math.pi / 2)
    assert isinstance(a, scene.ArrowPrimitive)


def test_disc_radii_are_the_one_sigma_spread_of_the_covariance():
    cov = [0.0] * 36
    cov[0], cov[7] = 0.02 ** 2, 0.01 ** 2
    assert scene.disc_radii(cov) == pytest.approx((0.02, 0.01))
    cov[7] = math.nan
    with pytest.raises(ValueError, match='finite'):
        scene.disc_radii(cov)
    with pytest.raises(ValueError, match='36'):
        scene.disc_radii([1.0] * 9)


def test_a_topic_that_stops_is_reported_once_and_again_when_it_resumes():
    watch = TopicWatch({'/push/mask': 2.0})
    assert watch.silent(100.0) == []                  # never heard: nothing to say
    watch.heard('/push/mask', 0.0)
    assert watch.silent(1.0) == []
    assert watch.silent(3.0)[0].startswith('/push/mask stopped: nothing for 3.0 s')
    assert watch.silent(10.0) == []                   # said once
    assert watch.heard('/push/mask', 11.0) == '/push/mask resumed'


def test_throttle_holds_back_repeats_and_counts_them():
    throttle = Throttle(5.0)
    assert throttle('a', 0.0) == 0
    assert throttle('a', 1.0) is None and throttle('a', 2.0) is None
    assert throttle('b', 2.0) == 0
    assert throttle('a', 6.0) == 2


def test_mailbox_keeps_only_the_latest_message_of_a_topic():
    box = Mailbox()
    for i in range(5):
        box.put('/push/mask', i)
    box.put('/push/status', 'x')
    assert box.take(0.0) == [('/push/mask', 4), ('/push/status', 'x')]
    assert box.dropped['/push/mask'] == 4
    assert box.take(0.01) == []


def test_what_the_mailbox_holds_at_a_stop_still_reaches_the_file(tmp_path):
    import threading

    from push_planner.view.node import Worker

    class Node:                                  # the worker's view of the ROS node
        warnings = []

        def get_logger(self):
            return type('Logger', (), {'warning': lambda _self, text: self.warnings.append(text)})()

        def ask_truth(self, _msg):
            pass

    box, stop, path = Mailbox(), threading.Event(), tmp_path / 'view.mcap'
    box.put('/push/status', (status(0.03, 0.5), T0))
    stop.set()                                   # the stop came before the worker took anything
    sink = ViewSink(port=None, save=str(path))
    Worker(box, ViewModel(), sink, Node(), stop).run()
    sink.close()
    assert 'planner/status' in final_scene(read_view(path))


def test_bad_input_becomes_a_warning_and_leaves_the_scene_alone():
    view = ViewModel()
    info = camera_info_msg(np.diag([500.0, 500.0, 1.0]), 64, 48, STAMP)
    assert [r.channel for r in view.on('/push/camera_info', info, T0)] == [model.CALIBRATION]
    assert view.on('/push/camera_info', info, T0 + 1) == []            # unchanged: not again
    good = view.on('/push/mask', mask_to_image(np.zeros((48, 64), np.uint8), STAMP), T0)
    assert [r.channel for r in good] == [model.MASK]
    wrong = view.on('/push/mask', mask_to_image(np.zeros((40, 64), np.uint8), STAMP), T0)
    assert 'mask is 64x40, the camera info says 64x48' in warnings(wrong)[0]
    broken = mask_to_image(np.zeros((48, 64), np.uint8), STAMP)
    broken.data = broken.data[:100]
    assert 'bytes' in warnings(view.on('/push/mask', broken, T0 + 10**10))[0]
    assert 'not finite' in warnings(view.on('/push/object_pose', pose(math.nan, 0.0, 0.0), T0))[0]
    assert 'not finite' in warnings(view.on('/push/pcom', pcom(0.0, math.inf), T0))[0]
    other = _header(PoseStamped(), frame='map')
    assert view.on('/push/object_pose', other, T0) == []        # the same topic again at once: held back
    assert "frame 'map' is not 'table'" in warnings(view.on('/push/object_pose', other, T0 + 10**10))[0]
    odd = JointState(name=['a', 'b'], position=[1.0])
    assert '2 joint names but 1 positions' in warnings(view.on('/joint_states', odd, T0))[0]
    assert view.entities == {}                        # nothing malformed was shown
    assert view.on('/push/command', None, T0) and view.warnings >= 7   # even a handler's crash


def test_the_saved_file_holds_the_scene_the_series_and_the_warnings(tmp_path):
    path = tmp_path / 'view.mcap'
    sink = ViewSink(port=None, save=str(path))
    view = ViewModel()
    feed = [
        ('/push/camera_info', camera_info_msg(np.diag([500.0, 500.0, 1.0]), 64, 48, STAMP)),
        ('/push/camera_pose', pose(0.0, 0.0, 0.0)),
        ('/push/mask', mask_to_image(np.pad(np.full((8, 8), 255, np.uint8), ((20, 20), (28, 28))), STAMP)),
        ('/push/object_state', object_state([(0.0, 0.0), (0.05, 0.0), (0.05, 0.04), (0.0, 0.04)])),
        ('/push/object_pose', pose(0.02, 0.02, 0.4)),
        ('/push/markers', planner_markers()),
        ('/push/command', command(7, (-0.1, 0.02), (0.0, 0.05))),
        ('/push/pcom', pcom(0.01, -0.02)),
        ('/push/pcom_covariance', covariance(0.015, 0.01)),
        ('/push/status', status(0.03, 0.5)),
        ('/push/status', status(math.nan, 0.25, reason='goal held: waiting for a mask')),
        ('/push/mask', mask_to_image(np.zeros((10, 10), np.uint8), STAMP)),     # wrong size
        ('/joint_states', JointState(name=['shoulder_pan_joint'], position=[0.5])),
    ]
    for i, (topic, msg) in enumerate(feed):
        sink.write(view.on(topic, msg, T0 + i * 10**8))
    result = PushResult(id=7, status=PushResult.REJECTED, reason='start on the object')
    result.header.frame_id = 'table'
    sink.write(view.on('/push/result', result, T0 + 2 * 10**9))
    sink.close()

    n = counts(path)
    assert n[model.SCENE] == 9 and n[model.ERRORS] == 2 and n[model.PLANNER] == 2
    assert n[model.MASK] == 1 and n[model.CALIBRATION] == 1 and n[model.TF] == 1 and n[model.JOINTS] == 1
    assert n[model.LOG] == 2
    messages = read_view(path)
    logs = [m.data['message'] for m in messages if m.topic == model.LOG]
    assert 'mask is 10x10' in logs[0] and 'push 7 REJECTED: start on the object' in logs[1]
    assert all(m.data['level'] == 3 for m in messages if m.topic == model.LOG)      # Warning
    shown = final_scene(messages)
    assert set(shown) == {'object/contour', 'object/pose', 'planner/goal', 'planner/push', 'push/7',
                          'pcom/estimate', 'planner/status'}
    push = shown['push/7']['arrows'][0]
    tail, heading = push['pose']['position'], 2 * math.atan2(push['pose']['orientation']['z'],
                                                             push['pose']['orientation']['w'])
    length = push['shaft_length'] + push['head_length']
    assert (tail['x'], tail['y']) == pytest.approx((-0.1, 0.02))
    assert (tail['x'] + length * math.cos(heading), tail['y'] + length * math.sin(heading)) == \
        pytest.approx((0.0, 0.05))
    assert push['color']['r'] == pytest.approx(scene.COLOURS['refused'][0])   # the result recoloured it
    estimate = shown['pcom/estimate']
    assert estimate['spheres'][0]['pose']['position']['x'] == pytest.approx(0.01)
    assert estimate['cylinders'][0]['size']['x'] / 2 == pytest.approx(0.015)
    assert estimate['cylinders'][0]['size']['y'] / 2 == pytest.approx(0.01)
    assert shown['object/contour']['lines'][0]['type'] == 1 and len(shown['object/contour']['lines'][0]['points']) == 4
    assert 'planner/subgoal' not in shown                                     # its marker was a DELETE
    errors = [m.data for m in messages if m.topic == model.ERRORS]
    assert errors[0]['position_error_cm'] == pytest.approx(3.0)
    assert errors[0]['orientation_error_deg'] == pytest.approx(math.degrees(0.5))
    assert errors[1]['position_error_cm'] is None                             # NaN: a gap, not a number
    assert 'goal held' in shown['planner/status']['texts'][0]['text']
    mask = next(m.data for m in messages if m.topic == model.MASK)
    assert (mask['width'], mask['height'], mask['encoding']) == (64, 48, 'mono8')
    assert np.frombuffer(mask['data'], np.uint8).sum() == 64 * 255
    calibration = next(m.data for m in messages if m.topic == model.CALIBRATION)
    assert calibration['K'][0] == 500.0 and calibration['frame_id'] == model.CAMERA_FRAME
    drawn = render(path, tmp_path / 'view.png')
    assert 'push/7' in drawn['entities'] and drawn['errors'] == 2
    assert (tmp_path / 'view.png').stat().st_size > 5000


def test_a_new_goal_clears_the_old_push_arrows_and_a_ground_truth_gives_the_pcom_error():
    view = ViewModel()
    view.on('/push/command', command(1, goal_id=1), T0)
    records = view.on('/push/command', command(2, goal_id=2), T0)
    assert set(view.entities) == {'push/2'}
    assert records[0].message is not None and view.on('/push/command', command(3, goal_id=2), T0)
    assert set(view.entities) == {'push/2', 'push/3'}
    view.on('/push/pcom', pcom(0.01, 0.0), T0)

    class Truth:
        success, message, pcom = True, '', Point(x=0.013, y=0.004)
    records = view.on(model.TRUTH, (stamp_ns(STAMP), Truth()), T0)
    error = next(r.message for r in records if r.channel == model.PCOM_ERROR)
    assert error['pcom_error_mm'] == pytest.approx(5.0)
    assert 'pcom/truth' in view.entities


def test_a_recorded_bag_shows_as_the_live_view_does(tmp_path):
    import threading

    from rclpy.serialization import serialize_message

    from push_planner.recording.bag import BagWriter, Topic
    from push_planner.view.node import replay
    with BagWriter(tmp_path / 'bag') as bag:
        for i, (topic, kind, msg) in enumerate([
                ('/push/command', 'push_msgs/msg/PushCommand', command(5, (0.1, 0.0), (0.15, 0.0))),
                ('/push/status', 'push_msgs/msg/PlannerStatus', status(0.04, 0.1)),
                ('/push/goal', 'geometry_msgs/msg/PoseStamped', pose(0.0, 0.0, 0.0))]):  # not shown
            bag.add_topic(Topic(topic, kind))
            bag.write(topic, serialize_message(msg), T0 + i)
    sink, view = ViewSink(port=None, save=str(tmp_path / 'view.mcap')), ViewModel()
    assert replay(tmp_path / 'bag', view, sink, threading.Event(), rate=None) == 2
    sink.close()
    messages = read_view(tmp_path / 'view.mcap')
    assert [m.log_time_ns for m in messages if m.topic == model.ERRORS] == [T0 + 1]   # the bag's times
    arrow = final_scene(messages)['push/5']['arrows'][0]
    assert arrow['pose']['position']['x'] == pytest.approx(0.1)
    assert arrow['shaft_length'] + arrow['head_length'] == pytest.approx(0.05)
