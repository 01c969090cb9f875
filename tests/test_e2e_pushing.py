"""End to end over DDS: the four nodes as separate processes push a novel object to a goal.

One graph for the module: each test starts from a still object (`idle`: a goal where the object
is, which preempts any episode left running and ends at once) and finds its goals' ids by where
they are, so the tests pass in any order and alone."""
import math
import sys

import numpy as np
import pytest
from geometry_msgs.msg import PointStamped, PoseStamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from push_planner.nodes.graph_client import GraphClient
from support.processes import Processes, output_of, stop

DOMAIN = 164
LATE_JOINER = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
pytestmark = [pytest.mark.ros, pytest.mark.domain(DOMAIN), pytest.mark.timeout(280)]


def goal_msg(x, y, yaw, frame='table') -> PoseStamped:
    msg = PoseStamped()
    msg.header.frame_id = frame
    msg.pose.position.x, msg.pose.position.y = x, y
    msg.pose.orientation.z, msg.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return msg


def goal_id_at(statuses, x, y) -> int:
    """The newest id the planner gave a goal at (x, y) (0 before its first status)."""
    return max((s.goal_id for s in statuses if abs(s.goal.x - x) < 1e-6 and abs(s.goal.y - y) < 1e-6),
               default=0)


def send_until_accepted(client, x, y, yaw, tries=20) -> int:
    """Sends the goal until the planner takes it (it may still wait for its first mask); its id."""
    from push_msgs.msg import PlannerStatus
    statuses = client.statuses
    goal_id = 0
    for _ in range(tries):
        known = goal_id_at(statuses, x, y)
        client.send_goal(x, y, yaw)
        client.spin_until(lambda: goal_id_at(statuses, x, y) > known, 10)
        goal_id = goal_id_at(statuses, x, y)
        mine = [s for s in statuses if s.goal_id == goal_id]
        if goal_id and not (mine[-1].outcome == PlannerStatus.OUTCOME_REJECTED and 'yet' in mine[-1].reason):
            return goal_id
        client.spin_until(lambda: False, 1.0)
    return goal_id


@pytest.fixture(scope='module')
def graph():
    with Processes(DOMAIN) as procs:
        proc = procs.start([sys.executable, '-m', 'push_planner.nodes.bringup', '--sim-args', 'mode:=fast',
                            'object:=arrow', 'initial_x:=-0.08', 'initial_y:=-0.05', 'initial_yaw:=0.3',
                            'seed:=3'])
        yield proc
        procs.__exit__(None, None, None)
        print(output_of(proc)[-4000:])


@pytest.fixture
def client(graph):
    """The test's graph client; the graph up."""
    with GraphClient(DOMAIN, 'test_e2e_pushing') as c:
        assert c.spin_until(lambda: c.poses and c.graph_up(), 90), 'graph did not come up'
        yield c


@pytest.fixture
def idle(client):
    """The object still: a goal where the tracked pose is now preempts any episode an earlier
    test left running and ends at once."""
    from push_msgs.msg import PlannerStatus
    goal_id = send_until_accepted(client, *client.tracked_pose())
    assert client.spin_until(lambda: any(s.goal_id == goal_id and s.outcome != PlannerStatus.OUTCOME_NONE
                                         for s in client.statuses), 60), 'the goal where the object is did not end'
    return client


def test_episode_reaches_the_goal_with_pcom_and_status(idle):
    from push_msgs.msg import PlannerStatus
    client, pcoms = idle, []
    # Transient local: the initial estimate comes right after the goal, and on a loaded machine
    # the PPE's writer may match this reader only later (this reader saw the writer first).
    pcom_sub = client.node.create_subscription(PointStamped, '/push/pcom', pcoms.append, LATE_JOINER)
    assert client.spin_until(lambda: pcom_sub.get_publisher_count() >= 1, 90), 'no PPE'
    client.spin_until(lambda: False, 1.0)
    pcoms.clear()                                 # an earlier episode's latched estimate

    def ended(goal_id):
        return next((s for s in client.statuses if s.goal_id == goal_id and s.outcome != 0), None)

    # Goals are absolute in the planner's tracked frame (/push/object_pose): a turn of 90 deg
    # from here is the tracked yaw now + 90 deg.
    start = client.ground_truth()                 # nothing moves the object before a goal
    target_yaw = client.tracked_pose()[2] + math.radians(90)
    goal_id = send_until_accepted(client, 0.06, 0.04, target_yaw)
    assert client.spin_until(lambda: ended(goal_id), 240), 'the episode did not end'
    end = ended(goal_id)
    mine = [s for s in client.statuses if s.goal_id == goal_id]
    # Success on ground truth: the true centroid within 5 cm of the goal, turned 90 deg +- 10 deg.
    final = client.ground_truth()
    miss = math.hypot(final[0] - 0.06, final[1] - 0.04)
    turn_error = abs(math.remainder(final[2] - start[2] - math.radians(90), 2 * math.pi))
    assert miss <= 0.05 and turn_error <= math.radians(10), \
        f'true pose {final} from {start}: {miss * 100:.1f} cm, {math.degrees(turn_error):.1f} deg off'
    assert end.outcome == PlannerStatus.OUTCOME_SUCCEEDED, f'{end.reason} after {end.total_steps} pushes'
    # Stage 1 first; the full planner may reach the goal region in it (stage 1 turns the object
    # too), so stage 2 need not come; when it does, within the paper's 26 steps.
    stages = [s.stage for s in mine if s.stage != PlannerStatus.STAGE_IDLE]
    assert stages[0] == PlannerStatus.STAGE_TRANSLATE and stages[-1] == PlannerStatus.STAGE_DONE, stages
    assert set(stages) <= {PlannerStatus.STAGE_TRANSLATE, PlannerStatus.STAGE_ORIENT, PlannerStatus.STAGE_DONE}
    assert stages == sorted(stages), f'stages went back: {stages}'
    assert max((s.step for s in mine if s.stage == PlannerStatus.STAGE_ORIENT), default=0) <= 26
    # One PCOM estimate at the start and one per executed push (the last may still be on its way),
    # all finite and in `table`.
    assert client.spin_until(lambda: len(pcoms) >= end.total_steps + 1, 10), (len(pcoms), end.total_steps)
    assert all(p.header.frame_id == 'table' and np.isfinite([p.point.x, p.point.y]).all() for p in pcoms)
    # /push/pcom is latched: a subscriber that comes after the episode still gets its last estimate.
    late = []
    client.node.create_subscription(PointStamped, '/push/pcom', late.append, LATE_JOINER)
    assert client.spin_until(lambda: late, 10), 'a late subscriber got no PCOM estimate'
    assert [m.header.stamp for m in late] == [pcoms[-1].header.stamp]


def test_bad_goals_are_rejected_and_a_new_goal_preempts(idle):
    from push_msgs.msg import PlannerStatus
    client = idle
    newest = client.newest_goal()
    statuses = []
    client.node.create_subscription(PlannerStatus, '/push/status',
                                    lambda s: s.goal_id > newest and statuses.append(s), 100)
    bad = (goal_msg(float('nan'), 0.0, 0.0), goal_msg(0.6, 0.0, 0.0), goal_msg(0.0, 0.0, 0.0, 'map'))
    kinds = ('NaN', 'outside the object workspace', "frame 'map'")

    def all_kinds_rejected():
        return all(any(k in s.reason for s in statuses) for k in kinds)
    # The goals reach the planner (its reader has matched), but its status writer may match this
    # reader only later on a loaded machine, and a status published before that is lost: send again.
    for _ in range(5):
        for msg in bad:
            client.goal_pub.publish(msg)
        if client.spin_until(all_kinds_rejected, 10):
            break
    assert all_kinds_rejected(), [(s.goal_id, s.reason) for s in statuses]
    assert all(s.outcome == PlannerStatus.OUTCOME_REJECTED for s in statuses)
    # Two good goals in a row: the second preempts the first (once the planner has a mask).
    first = send_until_accepted(client, 0.05, 0.0, 1.0)
    statuses = client.statuses
    client.send_goal(-0.05, 0.05, 0.0)
    assert client.spin_until(lambda: any(s.goal_id == first and s.outcome == PlannerStatus.OUTCOME_PREEMPTED
                                            for s in statuses) and goal_id_at(statuses, -0.05, 0.05), 30), \
        [(s.goal_id, s.stage, s.outcome, s.reason) for s in statuses]
    pre = next(s for s in statuses if s.goal_id == first and s.outcome == PlannerStatus.OUTCOME_PREEMPTED)
    assert pre.reason == f'preempted by goal {goal_id_at(statuses, -0.05, 0.05)}'


def test_readme_user_flow_with_ros2_commands(idle, tmp_path):
    """The README's flow as a user types it: `ros2 topic echo /push/pcom`, then `ros2 topic pub` a
    goal: the echo prints the estimates of the goal's pushes (stamped by masks after it)."""
    import re
    import shutil
    ros2 = shutil.which('ros2')
    goal = ('{header: {frame_id: table}, pose: {position: {x: 0.05, y: 0.0}, '
            'orientation: {z: 0.7071068, w: 0.7071068}}}')
    log = tmp_path / 'echo.log'

    def printed_after(ns: int) -> bool:
        return any(int(sec) * 10**9 + int(nsec) > ns for sec, nsec in
                   re.findall(r'stamp:\n    sec: (\d+)\n    nanosec: (\d+)', log.read_text()))
    client = idle
    with Processes(DOMAIN) as procs:
        listeners = client.node.count_subscribers('/push/pcom')
        echo = procs.start([ros2, 'topic', 'echo', '/push/pcom', 'geometry_msgs/msg/PointStamped'], log=log)
        # as a user would, send the goal once the echo listens (an episode can be over in 2 s)
        assert client.spin_until(lambda: client.node.count_subscribers('/push/pcom') > listeners, 60)
        client.spin_until(lambda: False, 1.0)
        # The planner holds a goal that comes before the graph is ready: one is enough. An episode
        # can end before the echo's reader has matched the PPE's writer (a few pushes in a second):
        # the latched last estimate reaches it all the same. If the object already was at the goal
        # (no push), then, as a user would, send another goal (elsewhere).
        for x in (0.05, -0.05, 0.05):
            sent, last = client.node.get_clock().now().nanoseconds, client.newest_goal()
            pub = procs.run([ros2, 'topic', 'pub', '--once', '/push/goal', 'geometry_msgs/msg/PoseStamped',
                             goal.replace('x: 0.05', f'x: {x}')], timeout=90)
            assert pub.returncode == 0, pub.stderr
            assert 'publishing #1: geometry_msgs.msg.PoseStamped(' in pub.stdout

            def ended_without_a_push():
                return any(s.goal_id > last and s.outcome != 0 and s.total_steps == 0 for s in client.statuses)
            if client.spin_until(lambda: printed_after(sent) or ended_without_a_push(), 50) and printed_after(sent):
                break
        assert printed_after(sent), f'ros2 topic echo printed no estimate after the goal:\n{log.read_text()}'
        assert echo.poll() is None, 'ros2 topic echo stopped'
        stop(echo)
    text = log.read_text()
    assert text.startswith('header:\n  stamp:\n') and '  frame_id: table\npoint:\n  x: ' in text
    assert text.endswith('---\n')
