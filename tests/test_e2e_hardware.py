"""End to end through the real-robot stack: `bringup --robot ur` (push_ur driving the sim that plays
ur_robot_driver) and `bringup --robot ur --camera rgbd` (and rgbd_mask on the sim's RealSense,
calibrated from its board by bringup first) reach a goal on the ground truth."""
import math
import sys

import pytest
from conftest import spin_until, true_pose
from geometry_msgs.msg import PoseStamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from support.processes import Processes

RELIABLE = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
LATE_JOINER = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
GOAL_XY = (0.02, 0.06)
TURN = math.radians(30)
pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.timeout(400)]


def _yaw(q) -> float:
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


@pytest.mark.parametrize('camera, domain', [pytest.param('mask', 226, marks=pytest.mark.domain(226)),
                                            pytest.param('rgbd', 227, marks=pytest.mark.domain(227))])
def test_a_goal_is_reached_on_ground_truth_through_the_hardware_stack(camera, domain, ros_node, tmp_path):
    from push_msgs.msg import PlannerStatus
    # The sim runs its trajectories as fast as it can, which a loaded machine makes slower than
    # real time: push_ur's margin for a controller's answer is widened from a real robot's 5 s.
    cmd = [sys.executable, '-m', 'push_planner.nodes.bringup', '--robot', 'ur', '--camera', camera,
           '--sim-args', 'object:=j_hook', 'initial_x:=-0.04', 'initial_y:=0.0', 'seed:=3',
           '--ur-args', 'result_margin:=60.0']
    with Processes(domain) as procs:
        log = tmp_path / 'graph.log'
        graph = procs.start(cmd, log=log)      # a file: the graph's output would fill a pipe
        statuses, poses = [], []
        ros_node.create_subscription(PlannerStatus, '/push/status', statuses.append, RELIABLE)
        ros_node.create_subscription(PoseStamped, '/push/object_pose', poses.append, LATE_JOINER)
        goals = ros_node.create_publisher(PoseStamped, '/push/goal', RELIABLE)
        try:
            assert spin_until(ros_node, lambda: graph.poll() is not None or (
                poses and goals.get_subscription_count() >= 1
                and ros_node.count_publishers('/push/pcom') >= 1
                and ros_node.count_publishers('/push/status') >= 1), 180) and graph.poll() is None, \
                'the graph did not come up'
            start = true_pose(ros_node)
            yaw = _yaw(poses[-1].pose.orientation) + TURN
            msg = PoseStamped()
            msg.header.frame_id = 'table'
            msg.pose.position.x, msg.pose.position.y = GOAL_XY
            msg.pose.orientation.z, msg.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
            goals.publish(msg)

            def ended():
                return next((s for s in statuses if s.stage == PlannerStatus.STAGE_DONE), None)
            assert spin_until(ros_node, ended, 300), 'the episode did not end'
            end = ended()
            final = true_pose(ros_node)
            miss = math.hypot(final[0] - GOAL_XY[0], final[1] - GOAL_XY[1])
            turn_error = abs(math.remainder(final[2] - start[2] - TURN, 2 * math.pi))
            assert end.outcome == PlannerStatus.OUTCOME_SUCCEEDED, f'{end.reason} ({end.total_steps} pushes)'
            assert end.total_steps >= 1
            assert miss <= 0.05 and turn_error <= math.radians(10), \
                f'true pose {miss * 100:.1f} cm, {math.degrees(turn_error):.1f} deg off'
        except AssertionError as err:
            raise AssertionError(f'{err}\n{log.read_text()[-4000:]}') from None
