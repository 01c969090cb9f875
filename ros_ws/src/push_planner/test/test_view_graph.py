"""The view beside the running graph: bringup (the sim in fast mode) and `view --save FILE`, one goal,
then the file read back: the pushes the planner commanded as arrows from their start to their end,
the PCOM disc as wide as the PPE's covariance says, the error series, the mask and the planner's text."""
import math
import pathlib
import sys
import time

import pytest
import rclpy
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[4] / 'tests'))
from support.processes import Processes, stop  # noqa: E402

DOMAIN = 213
RELIABLE = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
LATE_JOINER = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
pytestmark = [pytest.mark.ros, pytest.mark.domain(DOMAIN), pytest.mark.timeout(150)]


@pytest.fixture
def ros_node():
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=DOMAIN)
    node = rclpy.create_node('test_view_graph', context=context)
    yield node
    node.destroy_node()
    context.try_shutdown()


def spin_until(node, predicate, timeout: float) -> bool:
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    deadline = time.monotonic() + timeout
    try:
        while time.monotonic() < deadline and not predicate():
            executor.spin_once(timeout_sec=0.05)
        return bool(predicate())
    finally:
        executor.remove_node(node)


def test_the_saved_view_shows_the_pushes_the_pcom_disc_and_the_errors(ros_node, tmp_path):
    from push_msgs.msg import PlannerStatus, PushCommand, PushResult

    from push_planner.view import model
    from push_planner.view.readback import counts, final_scene, read_view
    saved = tmp_path / 'view.mcap'
    with Processes(DOMAIN) as procs:
        # the view first: the graph's nodes find its subscriptions as they come up, not once the
        # episode's per-decision messages (volatile, best effort) have gone by
        view_log = tmp_path / 'view.log'
        view = procs.start([sys.executable, '-m', 'push_planner.view.node', '--port', '0', '--save', str(saved)],
                           log=view_log)
        assert spin_until(ros_node, lambda: view.poll() is not None or ros_node.count_subscribers(
            '/push/status') >= 1, 30), 'the view did not come up'
        graph = procs.start([sys.executable, '-m', 'push_planner.nodes.bringup', '--sim-args', 'mode:=fast',
                             'object:=arrow', 'initial_x:=-0.08', 'initial_y:=-0.05', 'seed:=3'],
                            log=tmp_path / 'graph.log')
        commands, results, statuses, poses, covariances = [], [], [], [], []
        ros_node.create_subscription(PushCommand, '/push/command', commands.append, RELIABLE)
        ros_node.create_subscription(PushResult, '/push/result', results.append, RELIABLE)
        ros_node.create_subscription(PlannerStatus, '/push/status', statuses.append, RELIABLE)
        ros_node.create_subscription(PoseStamped, '/push/object_pose', poses.append, LATE_JOINER)
        ros_node.create_subscription(PoseWithCovarianceStamped, '/push/pcom_covariance', covariances.append,
                                     LATE_JOINER)
        goals = ros_node.create_publisher(PoseStamped, '/push/goal', RELIABLE)
        assert spin_until(ros_node, lambda: graph.poll() is not None or (
            poses and goals.get_subscription_count() >= 1 and ros_node.count_publishers('/push/pcom') >= 1
            and ros_node.count_subscribers('/push/markers') >= 1), 60), 'the graph or the view did not come up'
        # the view has matched the planner (its latched pose came): the statuses and markers to come reach it
        assert spin_until(ros_node, lambda: 'view: hearing /push/object_pose' in view_log.read_text(), 30), \
            view_log.read_text()[-3000:]
        goal = PoseStamped()
        goal.header.frame_id = 'table'
        goal.pose.orientation.w = 1.0                  # to the middle of the table, no turn
        for _ in range(10):                            # until the planner takes it (it may wait for a mask)
            goals.publish(goal)
            if spin_until(ros_node, lambda: any(s.goal_id and 'yet' not in s.reason for s in statuses), 3):
                break
        assert spin_until(ros_node, lambda: any(s.stage == PlannerStatus.STAGE_DONE for s in statuses), 40), \
            'the episode did not end'
        spin_until(ros_node, lambda: False, 1.5)        # the last messages reach the view
        assert stop(view) == 0, view_log.read_text()[-3000:]
        assert f'view: wrote {saved}' in view_log.read_text()

    n = counts(saved)
    assert n[model.MASK] >= 1 and n[model.CALIBRATION] >= 1 and n[model.TF] >= 1 and n[model.JOINTS] >= 1
    messages = read_view(saved)
    shown = final_scene(messages)
    executed = [r for r in results if r.status == PushResult.EXECUTED]
    assert executed, 'no push was executed'
    for cmd in commands:
        arrow = shown[f'push/{cmd.id}']['arrows'][0]
        tail, q = arrow['pose']['position'], arrow['pose']['orientation']
        heading, length = 2 * math.atan2(q['z'], q['w']), arrow['shaft_length'] + arrow['head_length']
        assert (tail['x'], tail['y']) == pytest.approx((cmd.start.x, cmd.start.y), abs=1e-9)
        assert (tail['x'] + length * math.cos(heading), tail['y'] + length * math.sin(heading)) == \
            pytest.approx((cmd.end.x, cmd.end.y), abs=1e-9)
    disc = shown['pcom/estimate']['cylinders'][0]['size']
    sigmas = [math.sqrt(c.pose.covariance[0]) for c in covariances]
    assert min(abs(disc['x'] / 2 - s) for s in sigmas) < 1e-9, (disc, sigmas)
    assert {'object/contour', 'object/pose', 'planner/goal', 'planner/status'} <= set(shown)
    errors = [m.data for m in messages if m.topic == model.ERRORS]
    finals = [s for s in statuses if s.stage == PlannerStatus.STAGE_DONE]
    assert errors and errors[-1]['position_error_m'] == pytest.approx(finals[-1].position_error)
    planner = [m.data for m in messages if m.topic == model.PLANNER]
    assert planner[-1]['stage'] == 'done' and planner[-1]['reason'] == finals[-1].reason
