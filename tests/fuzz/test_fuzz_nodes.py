"""Fuzzing every subscribed topic of the node graph (sim, perception, ppe, planner) over DDS.

One in-process node publishes at least FUZZ_MESSAGES hypothesis-generated messages per topic
(fuzz_messages.py; $PUSH_FUZZ_MESSAGES, 400 in `make test`, 2000 in `make fuzz`) as fast as the
graph takes them; after each topic every node must still be
up. Then every refused command and goal seen must carry a reason, and a normal episode, after a
reset, must reach its goal on ground truth. Each topic is fuzzed once per module, by the first test
that needs it (run alone, the last test fuzzes them all).
"""
import math
import os
import sys
import time

import pytest
from geometry_msgs.msg import PoseStamped
from hypothesis import HealthCheck, Phase, given, settings
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from fuzz_messages import FUZZ_TAG, TOPICS
from push_msgs.msg import PlannerStatus, PushResult
from rcl_interfaces.srv import ListParameters

from push_planner.nodes.graph_client import GraphClient
from support.processes import Processes

DOMAIN = 165
FUZZ_MESSAGES = int(os.environ.get('PUSH_FUZZ_MESSAGES', '400'))
NODES = {'sim', 'perception', 'ppe', 'planner'}
RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.timeout(60 + FUZZ_MESSAGES // 8)]
FUZZ = settings(max_examples=FUZZ_MESSAGES, deadline=None, database=None, derandomize=True,
                phases=[Phase.generate], suppress_health_check=list(HealthCheck))


class Fuzzer:
    """The graph's processes and one node that publishes to every topic and records the replies."""

    def __init__(self, proc):
        self.proc = proc
        self.client = GraphClient(DOMAIN, 'fuzzer')
        self.node, self.executor = self.client.node, self.client.executor
        self.spin_until = self.client.spin_until
        self.pubs = {t: self.node.create_publisher(kind, t, LATCHED if t == '/push/camera_pose'
                                                   else RELIABLE) for t, (kind, _) in TOPICS.items()}
        self.camera_poses = []
        self.node.create_subscription(PoseStamped, '/push/camera_pose', self.camera_poses.append,
                                      LATCHED)
        self.command_ids = set()
        self.clients = {}
        self.published = {topic: 0 for topic in TOPICS}

    @property
    def results(self) -> list:
        return [e for e in self.client.events if isinstance(e, PushResult)]

    def alive(self) -> set:
        """The graph's nodes that are down or do not answer a parameter request within 30 s
        (empty when all answer and bringup still runs; a loaded machine may take long)."""
        if self.proc.poll() is not None:
            return set(NODES) | {'bringup'}
        futures = {}
        for name in NODES:
            client = self.clients.get(name) or self.node.create_client(
                ListParameters, f'/{name}/list_parameters')
            self.clients[name] = client
            if client.wait_for_service(timeout_sec=20.0):
                futures[name] = client.call_async(ListParameters.Request())
        self.spin_until(lambda: all(f.done() for f in futures.values()), 30.0)
        return {name for name in NODES if name not in futures or not futures[name].done()}

    def fuzz(self, topic: str) -> None:
        """Publishes FUZZ_MESSAGES fuzzed messages on `topic`, unless that was done already."""
        if self.published[topic] >= FUZZ_MESSAGES:
            return
        strategy = TOPICS[topic][1]

        @FUZZ
        @given(strategy)
        def publish(msg):
            if topic == '/push/command':
                self.command_ids.add(msg.id)
            self.pubs[topic].publish(msg)
            self.published[topic] += 1
            self.executor.spin_once(timeout_sec=0.0)

        publish()
        self.spin_until(lambda: False, 1.0)

    def newest_goal(self) -> int:
        """The id of the newest goal the planner has answered."""
        return max((s.goal_id for s in self.planner_statuses()), default=0)

    def goals_taken(self, quiet: float = 3.0, timeout: float = 120.0) -> bool:
        """Spins until no status of a newer goal came for `quiet` s: the fuzzed goals waiting in
        the planner's queue have all been taken."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            newest = self.newest_goal()
            if not self.spin_until(lambda: self.newest_goal() > newest, quiet):
                return True
        return False

    def planner_statuses(self) -> list:
        return [s for s in self.client.statuses if not s.reason.startswith(FUZZ_TAG)]

    def close(self):
        self.client.close()


@pytest.fixture(scope='module')
def fuzzer(tmp_path_factory):
    log = tmp_path_factory.mktemp('fuzz') / 'graph.log'
    with Processes(DOMAIN) as procs:
        proc = procs.start([sys.executable, '-m', 'push_planner.nodes.bringup', '--sim-args', 'mode:=fast',
                            'object:=arrow', 'seed:=3'], log=log)
        f = Fuzzer(proc)
        try:
            assert f.spin_until(lambda: proc.poll() is not None or (f.camera_poses and not f.alive()),
                                90) and proc.poll() is None, 'graph did not come up'
            f.true_camera_pose = f.camera_poses[0]
            yield f
        finally:
            f.close()
            procs.__exit__(None, None, None)
            print(f'graph output: {log}\n', log.read_text()[-4000:])


@pytest.mark.parametrize('topic', list(TOPICS))
def test_every_node_survives_fuzzed_messages_on(fuzzer, topic):
    fuzzer.fuzz(topic)
    assert fuzzer.published[topic] >= FUZZ_MESSAGES
    missing = fuzzer.alive()
    assert not missing, f'{sorted(missing)} died after {fuzzer.published[topic]} messages on {topic}'


@pytest.mark.timeout(150 + FUZZ_MESSAGES // 3)     # alone, it fuzzes every topic first
def test_refusals_carry_reasons_and_a_normal_episode_succeeds_after_the_fuzz(fuzzer):
    for topic in TOPICS:
        fuzzer.fuzz(topic)
    print('fuzzed messages per topic:', fuzzer.published)
    assert all(n >= FUZZ_MESSAGES for n in fuzzer.published.values()), fuzzer.published
    missing = fuzzer.alive()
    assert not missing, f'{sorted(missing)} died in the fuzz'
    answered = [r for r in fuzzer.results if r.id in fuzzer.command_ids
                and not r.reason.startswith(FUZZ_TAG)]
    assert answered, 'the sim answered none of the fuzzed commands'
    silent = [r for r in answered if r.status != PushResult.EXECUTED and not r.reason.strip()]
    assert not silent, silent[:3]
    statuses = fuzzer.planner_statuses()
    ended = [s for s in statuses if s.outcome not in (PlannerStatus.OUTCOME_NONE,
                                                             PlannerStatus.OUTCOME_SUCCEEDED)]
    assert any(s.outcome == PlannerStatus.OUTCOME_REJECTED for s in ended), \
        f'no goal was refused in {len(statuses)} statuses'
    assert all(s.reason.strip() for s in ended), [s for s in ended if not s.reason.strip()]

    # Undo what the fuzz may have left: fuzzed goals still queued (one would preempt the goal
    # below), the object moved by fuzzed pushes, a wrong latched camera pose.
    assert fuzzer.goals_taken(), 'the planner still takes fuzzed goals'
    fuzzer.pubs['/push/camera_pose'].publish(fuzzer.true_camera_pose)
    client = fuzzer.client
    client.reset(client.reset_request(object_name='arrow', x=-0.08, y=-0.05, yaw=0.3, seed=3))
    fuzzer.spin_until(lambda: False, 2.0)       # fresh masks with the true camera

    start = client.ground_truth()
    # Goals are absolute in the planner's tracked frame (/push/object_pose): a turn of 90 deg from
    # here is the tracked yaw now + 90 deg, as a user would compose it from the echoed pose.
    target_yaw = client.tracked_pose()[2] + math.pi / 2
    last = fuzzer.newest_goal()
    client.send_goal(0.06, 0.04, target_yaw)

    def mine():
        # by its position: fuzzed goals still queued, and the held one's repeated statuses, may
        # come after it on a loaded machine
        return [s for s in fuzzer.planner_statuses() if s.goal_id > last
                and abs(s.goal.x - 0.06) < 1e-9 and abs(s.goal.y - 0.04) < 1e-9]
    assert fuzzer.spin_until(mine, 90.0), \
        f'no status for the goal after goal {last}: {[s.goal_id for s in fuzzer.planner_statuses()[-5:]]}'
    goal_id = mine()[0].goal_id

    def end():
        return next((s for s in fuzzer.planner_statuses() if s.goal_id == goal_id
                     and s.outcome != PlannerStatus.OUTCOME_NONE), None)
    assert fuzzer.spin_until(end, 120.0), 'the episode did not end'
    final = client.ground_truth()
    miss = math.hypot(final[0] - 0.06, final[1] - 0.04)
    turn_error = abs(math.remainder(final[2] - start[2] - math.pi / 2, 2 * math.pi))
    assert miss <= 0.05 and turn_error <= math.radians(10), \
        f'{end().reason}: true pose {miss * 100:.1f} cm, {math.degrees(turn_error):.1f} deg off'
    assert end().outcome == PlannerStatus.OUTCOME_SUCCEEDED, end().reason
    assert not fuzzer.alive()
