"""A ROS user's goals over DDS (bringup in fast mode): a goal sent right after start-up is held and
reached; a goal re-published at 1 Hz settles (absolute in the tracked pose, repeats change
nothing) and the true turn matches; the PushToPose action gives feedback per push and cancels
after the push in flight; markers; a live parameter changes the next decision."""
import math
import shutil
import subprocess
import sys
import time

import pytest
from rclpy.action import ActionClient
from rclpy.qos import QoSProfile, ReliabilityPolicy

from push_msgs.action import PushToPose
from push_msgs.msg import PlannerStatus, PushCommand
from push_planner.nodes.graph_client import GraphClient
from support.processes import Processes, output_of
from visualization_msgs.msg import MarkerArray

DOMAIN = 126
pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.domain(DOMAIN), pytest.mark.timeout(400)]
ROS2 = shutil.which('ros2')
RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
PS = PlannerStatus


def yaw_of(q) -> float:
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


def pose_yaml(x, y, yaw) -> str:
    return (f'{{header: {{frame_id: table}}, pose: {{position: {{x: {x}, y: {y}}}, '
            f'orientation: {{z: {math.sin(yaw / 2)}, w: {math.cos(yaw / 2)}}}}}}}')


class Watch(GraphClient):
    """The graph client, and the commands and markers the graph publishes."""

    def __init__(self):
        super().__init__(DOMAIN, 'goal_interfaces_test')
        self.commands, self.markers = [], []
        self.node.create_subscription(PushCommand, '/push/command',
                                      lambda m: self.commands.append((time.monotonic(), m)), RELIABLE)
        self.node.create_subscription(MarkerArray, '/push/markers', self.markers.append, RELIABLE)

    def until(self, predicate, timeout):
        return self.spin_until(predicate, timeout)

    def goal_id_of(self, x, y):
        """The id the planner gave the goal at (x, y) (0 before its first status)."""
        return next((s.goal_id for s in self.statuses if abs(s.goal.x - x) < 1e-6 and abs(s.goal.y - y) < 1e-6), 0)

    def ended(self, goal_id=None):
        return next((s for s in reversed(self.statuses) if s.stage == PS.STAGE_DONE
                     and (goal_id is None or s.goal_id == goal_id)), None)

    def true_yaw(self) -> float:
        return self.ground_truth()[2]


@pytest.fixture(scope='module')
def graph():
    """(processes, seconds from bringup to the first goal, that goal's `ros2 topic pub`, a Watch
    that listens from before bringup, what the Watch had heard of the first goal when it was
    ended: (reached, its statuses)). The first goal is left to end before any test runs, so that
    no test preempts it, whichever runs first."""
    watch = Watch()
    with Processes(DOMAIN) as procs:
        started = time.monotonic()
        bringup = procs.start([sys.executable, '-m', 'push_planner.nodes.bringup', '--sim-args', 'mode:=fast',
                               'object:=arrow', 'initial_x:=-0.06', 'initial_y:=-0.04', 'initial_yaw:=0.3',
                               'seed:=3'])
        # As a script would: the goal goes out as soon as the graph is started.
        first = procs.start([ROS2, 'topic', 'pub', '--once', '/push/goal', 'geometry_msgs/msg/PoseStamped',
                             pose_yaml(0.04, -0.04, 0.0)])
        delay = time.monotonic() - started

        def reached():        # the latched tracked pose (its statuses may precede our discovery)
            if not watch.poses:
                return False
            p = watch.poses[-1].pose
            return (math.hypot(p.position.x - 0.04, p.position.y + 0.04) < 0.05
                    and abs(math.degrees(yaw_of(p.orientation))) < 10.0)

        watch.until(lambda: first.poll() is not None and watch.ended(watch.goal_id_of(0.04, -0.04)), 180)
        outcome = (reached(), list(watch.statuses))
        yield procs, delay, first, watch, outcome
        procs.__exit__(None, None, None)
        print(output_of(bringup)[-5000:])
    watch.close()


@pytest.fixture
def watch(graph):
    """The graph's Watch with what earlier tests heard forgotten."""
    watch = graph[3]
    for heard in (watch.statuses, watch.commands, watch.markers):
        heard.clear()
    return watch


def test_a_goal_sent_at_start_up_is_held_and_reached(graph):
    _procs, delay, first, watch, (reached, statuses) = graph
    assert delay < 1.0, f'the goal was sent {delay:.1f} s after bringup'
    assert first.wait(timeout=120) == 0, output_of(first)
    assert reached, (watch.poses[-1:], [(s.goal_id, s.reason) for s in statuses])
    assert not [s for s in statuses if s.goal_id == 1 and s.stage == PS.STAGE_DONE
                and s.outcome != PS.OUTCOME_SUCCEEDED]


def test_a_goal_republished_at_1hz_settles_with_the_true_turn(graph, watch):
    procs = graph[0]
    assert watch.until(lambda: watch.poses, 20), 'no /push/object_pose'
    here, yaw0 = watch.poses[-1].pose, watch.true_yaw()
    turn = math.radians(60)
    target = (round(here.position.x + 0.05, 3), round(here.position.y + 0.04, 3), yaw_of(here.orientation) + turn)
    pub = procs.start([ROS2, 'topic', 'pub', '-r', '1', '/push/goal', 'geometry_msgs/msg/PoseStamped',
                       pose_yaml(*target)])
    try:
        assert watch.until(lambda: watch.goal_id_of(*target[:2]), 60), 'the goal was not heard'
        goal_id = watch.goal_id_of(*target[:2])
        assert watch.until(lambda: watch.ended(goal_id), 240), 'the episode did not end'
        end = watch.ended(goal_id)
        assert end.outcome == PS.OUTCOME_SUCCEEDED, end.reason
        watch.statuses[:] = [s for s in watch.statuses if s.goal_id >= goal_id]
        watch.until(lambda: False, 12.0)                        # ~12 more copies of the goal
        assert watch.ended(goal_id).outcome == PS.OUTCOME_SUCCEEDED
        # Commands and statuses are separate topics, so a command issued before the end may be
        # delivered after its status: count the ones the planner issued after it.
        ended_ns = end.header.stamp.sec * 10**9 + end.header.stamp.nanosec
        late = [c for _, c in watch.commands if c.header.stamp.sec * 10**9 + c.header.stamp.nanosec > ended_ns]
        assert not late, 'a repeated goal moved the object again'
        assert {s.goal_id for s in watch.statuses} == {goal_id}, 'a repeat became a new goal'
    finally:
        pub.terminate()
        pub.wait(timeout=10)
    turned = math.degrees(math.remainder(watch.true_yaw() - yaw0, 2 * math.pi))
    assert turned == pytest.approx(60.0, abs=15.0)


def _send(client, watch, goal, feedback):
    sent = client.send_goal_async(goal, feedback_callback=feedback.append)
    assert watch.until(sent.done, 30)
    handle = sent.result()
    assert handle.accepted
    return handle


def _target(watch, dx, dy, turn):
    assert watch.until(lambda: watch.poses, 20), 'no /push/object_pose'
    p = watch.poses[-1].pose
    goal = PushToPose.Goal()
    goal.target.header.frame_id = 'table'
    goal.target.pose.position.x, goal.target.pose.position.y = p.position.x + dx, p.position.y + dy
    yaw = yaw_of(p.orientation) + turn
    goal.target.pose.orientation.z, goal.target.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return goal


def test_the_action_gives_feedback_per_push_and_cancels_after_the_push_in_flight(graph, watch):
    client = ActionClient(watch.node, PushToPose, '/push/push_to_pose')
    assert client.wait_for_server(timeout_sec=30)
    feedback = []
    handle = _send(client, watch, _target(watch, -0.04, 0.03, math.radians(-45)), feedback)
    result = handle.get_result_async()
    assert watch.until(result.done, 240)
    res = result.result().result
    assert res.outcome == PushToPose.Result.OUTCOME_SUCCEEDED, res.reason
    assert res.cause == PushToPose.Result.CAUSE_NONE
    pushes = res.translate_pushes + res.orient_pushes
    watch.until(lambda: len(feedback) > pushes, 5.0)         # the last feedback may trail the result
    assert pushes >= 1 and len(feedback) == pushes + 1      # one per decision: after every push, and the last
    assert [f.feedback.total_steps for f in feedback] == list(range(pushes + 1))
    assert feedback[-1].feedback.object_pose.header.frame_id == 'table'
    assert res.position_error < 0.05 and res.orientation_error < math.radians(10), res

    feedback.clear()
    handle = _send(client, watch, _target(watch, 0.10, -0.06, math.radians(150)), feedback)
    assert watch.until(lambda: any(f.feedback.total_steps >= 2 for f in feedback), 120)
    cancel = handle.cancel_goal_async()
    assert watch.until(cancel.done, 30) and cancel.result().goals_canceling
    cancelled_at = time.monotonic()
    result = handle.get_result_async()
    assert watch.until(result.done, 60)
    res = result.result().result
    assert res.outcome == PushToPose.Result.OUTCOME_CANCELED and 'cancelled' in res.reason
    assert res.cause == PushToPose.Result.CAUSE_CANCELED
    assert result.result().status == 5                      # GoalStatus.STATUS_CANCELED
    ended_at = time.monotonic()
    watch.until(lambda: False, 5.0)
    after = [t for t, _ in watch.commands if t > cancelled_at]
    assert len(after) <= 1, 'pushes were sent after the cancel (beyond the one in flight)'
    assert not [t for t, _ in watch.commands if t > ended_at]
    assert watch.ended().outcome == PS.OUTCOME_CANCELED and watch.ended().cause == PS.CAUSE_CANCELED


def test_markers_and_a_live_parameter(graph, watch):
    procs = graph[0]
    ok = procs.run([ROS2, 'param', 'set', '/planner', 'candidates', '100'])
    assert ok.stdout.strip() == 'Set parameter successful', ok.stderr
    bad = procs.run([ROS2, 'param', 'set', '/planner', 'candidates', '0'])
    assert bad.stderr.strip() == 'Setting parameter failed: candidates must be positive, got 0'
    locked = procs.run([ROS2, 'param', 'set', '/planner', 'cap_path', 'other.pt'])
    assert 'read-only' in locked.stderr
    assert watch.until(lambda: watch.poses, 20), 'no /push/object_pose'
    p = watch.poses[-1].pose                                 # a 90 deg turn in place: stage 2
    pub = procs.run([ROS2, 'topic', 'pub', '--once', '/push/goal', 'geometry_msgs/msg/PoseStamped',
                     pose_yaml(p.position.x, p.position.y, yaw_of(p.orientation) + math.pi / 2)], timeout=60)
    assert pub.returncode == 0
    assert watch.until(lambda: watch.goal_id_of(p.position.x, p.position.y), 60), 'the goal was not heard'
    assert watch.until(lambda: watch.ended(watch.goal_id_of(p.position.x, p.position.y)), 240)
    stage2 = [s.reason for s in watch.statuses if s.stage == PS.STAGE_ORIENT]
    assert stage2 and all('/100 candidates valid' in r for r in stage2), stage2
    pushes = [m for m in watch.markers if len(m.markers) == 8 and len(m.markers[3].points) == 2]   # with a push
    assert pushes, 'no /push/markers with a push'
    goal, contour, _subgoal, push, _pcom, _others, _spread, _predicted = pushes[0].markers
    assert any(len(m.markers[5].points) >= 2 for m in watch.markers), 'no faded candidates'
    assert goal.header.frame_id == 'table' and len(goal.points) > 10 and len(contour.points) > 10
    assert push.type == push.ARROW and len(push.points) == 2
