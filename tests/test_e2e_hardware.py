"""End to end through the real-robot stack: `bringup --robot ur` (push_ur driving the sim that plays
ur_robot_driver) and `bringup --robot ur --camera rgbd` (and rgbd_mask on the sim's RealSense,
calibrated from its board by bringup first) reach a goal on the ground truth."""
import math
import sys

import pytest

from push_planner.nodes.graph_client import GraphClient
from support.processes import Processes

GOAL_XY = (0.02, 0.06)
TURN = math.radians(30)
pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.timeout(400)]


@pytest.mark.parametrize('camera, domain', [pytest.param('mask', 226, marks=pytest.mark.domain(226)),
                                            pytest.param('rgbd', 227, marks=pytest.mark.domain(227))])
def test_a_goal_is_reached_on_ground_truth_through_the_hardware_stack(camera, domain, tmp_path):
    from push_msgs.msg import PlannerStatus
    # The sim runs its trajectories as fast as it can, which a loaded machine makes slower than
    # real time: push_ur's margin for a controller's answer is widened from a real robot's 5 s.
    cmd = [sys.executable, '-m', 'push_planner.nodes.bringup', '--robot', 'ur', '--camera', camera,
           '--sim-args', 'object:=j_hook', 'initial_x:=-0.04', 'initial_y:=0.0', 'seed:=3',
           '--ur-args', 'result_margin:=60.0']
    log = tmp_path / 'graph.log'
    with Processes(domain) as procs, GraphClient(domain, 'test_e2e_hardware') as client:
        graph = procs.start(cmd, log=log)      # a file: the graph's output would fill a pipe
        try:
            assert client.spin_until(lambda: graph.poll() is not None or (client.poses and client.graph_up()),
                                     180) and graph.poll() is None, 'the graph did not come up'
            start = client.ground_truth()
            client.send_goal(*GOAL_XY, client.tracked_pose()[2] + TURN)
            end = client.wait_final(0, 300)
            assert end, 'the episode did not end'
            final = client.ground_truth()
            miss = math.hypot(final[0] - GOAL_XY[0], final[1] - GOAL_XY[1])
            turn_error = abs(math.remainder(final[2] - start[2] - TURN, 2 * math.pi))
            assert end.outcome == PlannerStatus.OUTCOME_SUCCEEDED, f'{end.reason} ({end.total_steps} pushes)'
            assert end.total_steps >= 1
            assert miss <= 0.05 and turn_error <= math.radians(10), \
                f'true pose {miss * 100:.1f} cm, {math.degrees(turn_error):.1f} deg off'
        except AssertionError as err:
            raise AssertionError(f'{err}\n{log.read_text()[-4000:]}') from None
