"""The PPE and planner nodes over DDS with perception and an in-test driver (a fast PushWorld).

Untrained models (saved to tmp_path): these tests check the protocol, not pushing success. The
driver answers /push/command per its `mode`: 'execute' pushes and publishes the mask after it,
then the PushResult; 'slow' does the same 1.5 s later; 'reject' refuses; 'hold' never answers.
`before_result(msg)`, when set, runs just before a result is published (a stale result, a
teleported object).

A graph (perception, PPE, planner, each a process that takes seconds of CPU to start) serves
several tests: those with the same planner parameters share it, the driver reset between them
(`Graph.reset`); a test that needs a graph that has seen nothing yet asks for a fresh one, which
then replaces the used one. Each kind of graph is an xdist group of its own.
"""
import contextlib
import math
import os
import pathlib
import sys
import threading
import time

import numpy as np
import pytest
import rclpy
from geometry_msgs.msg import PointStamped, PoseStamped, PoseWithCovarianceStamped
from push_msgs.msg import ObjectState, PlannerStatus, PushCommand, PushResult
from rclpy.executors import MultiThreadedExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image

from push_perception.ros_io import camera_info_msg, mask_to_image, stamp_ns
from push_planner.models.cap import CAP
from push_planner.models.fde import FDE
from push_planner.models.ppe import PPE
from push_planner.models.weights import save_model
from push_sim.objects import ObjectSpec
from push_sim.world import PushWorld

REPO = pathlib.Path(__file__).resolve().parents[4]
sys.path.insert(0, str(REPO / 'tests'))
from support.processes import Processes, output_of

SRC = REPO / 'ros_ws' / 'src'
LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL, reliability=ReliabilityPolicy.RELIABLE)
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
L_BLOCK = ((0.0, 0.0), (0.08, 0.0), (0.08, 0.03), (0.03, 0.03), (0.03, 0.07), (0.0, 0.07))
START = (-0.05, -0.04, 0.2)          # the object's pose in a new (or reset) driver's world


class Driver:
    """A minimal push driver and observer in one node, spun in a background thread."""

    def __init__(self, domain_id: int):
        self.goals_sent = 0
        self.goals_ended = 0             # the newest goal that reset() saw end (0: none)
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node('fake_driver', context=self.context)
        self.world = PushWorld('fast')
        spec = ObjectSpec('l_block', 'polygon', 0.04, 0.3, 0.5, L_BLOCK, pcom=(0.008, 0.0))
        self.world.reset(spec, START)
        self.mode, self.publishing = 'execute', False
        self.republish = None            # a mask message that _tick sends again (the same stamp)
        self.commands, self.results, self.statuses, self.pcoms = [], [], [], []
        self.times = {}                  # ('command' | 'result', id) -> monotonic time
        self.before_result = None
        self.lock = threading.Lock()
        n = self.node
        self.mask_pub = n.create_publisher(Image, '/push/mask', 10)
        self.info_pub = n.create_publisher(CameraInfo, '/push/camera_info', 10)
        self.pose_pub = n.create_publisher(PoseStamped, '/push/camera_pose', LATCHED)
        # on a node of its own, not spun: a test can remove it while the executor spins
        self.result_node = rclpy.create_node('fake_driver_results', context=self.context)
        self.result_pub = self.result_node.create_publisher(PushResult, '/push/result', RELIABLE)
        self.goal_pub = n.create_publisher(PoseStamped, '/push/goal', RELIABLE)
        n.create_subscription(PushCommand, '/push/command', self._on_command, RELIABLE)
        n.create_subscription(PlannerStatus, '/push/status', lambda m: self._keep(self.statuses, m), RELIABLE)
        n.create_subscription(PointStamped, '/push/pcom', lambda m: self._keep(self.pcoms, m), RELIABLE)
        self.pcom_covariances = []
        n.create_subscription(PoseWithCovarianceStamped, '/push/pcom_covariance',
                              lambda m: self._keep(self.pcom_covariances, m), RELIABLE)
        self.poses = []
        n.create_subscription(PoseStamped, '/push/object_pose', lambda m: self._keep(self.poses, m), LATCHED)
        self.valid_states = self.invalid_states = 0
        n.create_subscription(ObjectState, '/push/object_state', self._on_state, 10)
        n.create_timer(0.3, self._tick)
        self.executor = MultiThreadedExecutor(num_threads=2, context=self.context)
        self.executor.add_node(n)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def _keep(self, box, msg):
        with self.lock:
            box.append(msg)

    def _on_state(self, msg):
        self.valid_states += int(msg.valid)
        self.invalid_states += int(not msg.valid)

    def _publish_mask(self):
        msg = mask_to_image(self.world.render_mask(), self.node.get_clock().now().to_msg())
        self.mask_pub.publish(msg)
        return msg.header.stamp

    def _tick(self):
        if not self.publishing:
            return
        info = self.world.camera_info()
        self.info_pub.publish(camera_info_msg(info['K'], info['width'], info['height'],
                                              self.node.get_clock().now().to_msg()))
        pose = PoseStamped()
        pose.header.frame_id = 'table'
        (pose.pose.position.x, pose.pose.position.y, pose.pose.position.z) = info['position']
        q = pose.pose.orientation
        q.x, q.y, q.z, q.w = info['quaternion']
        self.pose_pub.publish(pose)
        with self.lock:
            if self.republish is not None:
                self.mask_pub.publish(self.republish)
            else:
                self._publish_mask()

    def _on_command(self, msg: PushCommand):
        self._keep(self.commands, msg)
        self.times['command', msg.id] = time.monotonic()
        if self.mode == 'hold':
            return
        if self.mode == 'slow':
            threading.Timer(1.5, self._answer, (msg,)).start()
            return
        self._answer(msg)

    def _answer(self, msg: PushCommand):
        result = PushResult(id=msg.id, goal_id=msg.goal_id, start=msg.start, end=msg.end)
        result.header.frame_id = 'table'
        if self.mode == 'reject':
            result.status, result.reason = PushResult.REJECTED, 'test driver refuses every push'
        else:
            with self.lock:
                out = self.world.push((msg.start.x, msg.start.y), (msg.end.x, msg.end.y))
                result.status = PushResult.EXECUTED if out.ok else PushResult.REJECTED
                result.reason = out.reason
                result.mask_stamp = self._publish_mask()
        if self.before_result is not None:
            self.before_result(msg)
        self.times['result', msg.id] = time.monotonic()
        self.result_pub.publish(result)
        self._keep(self.results, result)

    def send_goal(self, x, y, yaw, frame='table'):
        msg = PoseStamped()
        msg.header.frame_id = frame
        msg.pose.position.x, msg.pose.position.y = x, y
        msg.pose.orientation.z, msg.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        self.goal_pub.publish(msg)
        self.goals_sent += 1

    def wait(self, predicate, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                value = predicate()
            if value:
                return value
            time.sleep(0.05)
        with self.lock:
            return predicate()

    def status_of(self, goal_id, outcome=None):
        return next((s for s in self.statuses if s.goal_id == goal_id and
                     (outcome is None or s.outcome == outcome)), None)

    def drop_result_publisher(self):
        """No driver is up any more, as far as the planner can tell (reset() brings it back)."""
        self.result_node.destroy_publisher(self.result_pub)
        self.result_pub = None

    def reset(self, timeout: float = 30.0) -> None:
        """For the next test on the same graph: the newest goal ended (pending pushes refused),
        the object back at START, the driver's settings and what it heard as when it was made."""
        if self.result_pub is None:
            self.result_pub = self.result_node.create_publisher(PushResult, '/push/result', RELIABLE)
        self.before_result, self.republish, self.mode = None, None, 'reject'
        self.wait(lambda: all(('result', c.id) in self.times for c in self.commands), 3.0)  # 'slow'
        with self.lock:
            pending = [c for c in self.commands if ('result', c.id) not in self.times]   # 'hold'
        for command in pending:
            self._answer(command)
        newest = self.goals_sent

        def ended():
            return newest == self.goals_ended or any(
                s.goal_id == newest and s.outcome != PlannerStatus.OUTCOME_NONE for s in self.statuses)
        assert self.wait(ended, timeout), f'goal {newest} did not end'
        self.goals_ended = newest
        with self.lock:
            self.world.reset(self.world.spec, START)
            for box in (self.commands, self.results, self.statuses, self.pcoms, self.pcom_covariances):
                box.clear()
            self.times.clear()
            self.valid_states = self.invalid_states = 0
            self.mode, self.publishing = 'execute', False

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        self.result_node.destroy_node()
        self.context.try_shutdown()
        self.world.close()


# the graph of the tests of bad goals and timeouts (the other tests': no parameters)
BAD_GOAL_PARAMS = ('-p', 'result_timeout:=2.0', '-p', 'mask_timeout:=4.0')
BAD_GOALS = 'test_nodes_bad_goals'      # the xdist groups of the two kinds of graph
EPISODES = 'test_nodes_episodes'


@pytest.fixture(scope='module')
def models(tmp_path_factory):
    import torch
    folder = tmp_path_factory.mktemp('models')
    torch.manual_seed(0)
    for name, model in (('cap', CAP()), ('fde', FDE()), ('ppe', PPE())):
        save_model(model, folder / f'{name}.pt', {}, {'note': 'untrained, for tests'}, {})
    return folder


class GraphProcesses(Processes):
    """Processes that find the nodes in this checkout and the test's untrained models."""

    def __init__(self, domain_id: int, models: pathlib.Path):
        super().__init__(domain_id)
        self.models = models

    @property
    def env(self) -> dict:
        env = super().env
        path = os.pathsep.join([str(SRC / p) for p in ('push_perception', 'push_planner', 'push_sim')]
                               + [env.get('PYTHONPATH', '')])
        return {**env, 'PYTHONPATH': path, 'PUSH_MODELS_DIR': str(self.models)}


class Graph:
    """Perception, the PPE and the planner (their output in log files) and a Driver, on one domain."""

    def __init__(self, domain_id: int, models: pathlib.Path, folder: pathlib.Path, planner_params: tuple):
        self.planner_params, self.used, self.broken = planner_params, False, False
        self.driver = Driver(domain_id)
        self.procs = GraphProcesses(domain_id, models)
        self.logs = {name: folder / f'{name}_{domain_id}.log' for name in ('perception', 'ppe', 'planner')}
        commands = {'perception': ['push_perception.perception_node'], 'ppe': ['push_planner.nodes.ppe_node'],
                    'planner': ['push_planner.nodes.planner_node', '--ros-args', '-p', 'candidates:=100',
                                *planner_params]}
        self.nodes = {name: self.procs.start([sys.executable, '-m', *command], log=str(self.logs[name]))
                      for name, command in commands.items()}

    def log(self, name: str) -> str:
        return self.logs[name].read_text()

    def dump(self) -> str:
        return '\n'.join(f'--- {k} (rc {p.poll()})\n{self.log(k)[-3000:]}' for k, p in self.nodes.items())

    @contextlib.contextmanager
    def checked(self):
        """A test's use of the graph: a failed assert gets the nodes' output, and a test that fails
        leaves a graph that the next test does not take."""
        try:
            yield self.driver
            assert all(p.poll() is None for p in self.nodes.values()), 'a node died'
        except AssertionError as err:
            self.broken = True
            raise AssertionError(f'{err}\n{self.dump()}') from None
        except BaseException:
            self.broken = True
            raise

    def close(self):
        self.procs.__exit__(None, None, None)
        self.driver.close()


class Graphs:
    """The module's graphs, one up at a time. A kind of graph (its planner parameters) has domains
    of its own, so that kinds in different xdist workers never meet."""
    DOMAINS = {(): (167, 169, 171), BAD_GOAL_PARAMS: (166, 168, 170)}

    def __init__(self, models: pathlib.Path, folder: pathlib.Path):
        self.models, self.folder = models, folder
        self.current: Graph | None = None
        self.started = {kind: 0 for kind in self.DOMAINS}

    def get(self, planner_params: tuple = (), fresh: bool = False) -> Graph:
        """A graph with these planner parameters, up: the current one, reset, unless it has other
        parameters, a test failed on it, or `fresh` asks for one that no test has used yet."""
        graph = self.current
        if graph is not None and (graph.planner_params != planner_params or graph.broken
                                  or (fresh and graph.used)):
            self.close()
            graph = None
        if graph is None:
            domains = self.DOMAINS[planner_params]        # (again after tests that failed)
            domain = domains[self.started[planner_params] % len(domains)]
            self.started[planner_params] += 1
            graph = self.current = Graph(domain, self.models, self.folder, planner_params)
            with graph.checked() as driver:
                _up(driver)
        elif graph.used:
            with graph.checked() as driver:
                driver.reset()
        graph.used = True
        return graph

    def close(self):
        if self.current is not None:
            self.current.close()
            self.current = None


@pytest.fixture(scope='module')
def graphs(models, tmp_path_factory):
    graphs = Graphs(models, tmp_path_factory.mktemp('graphs'))
    yield graphs
    graphs.close()


def _up(driver, timeout=60.0):
    n = driver.node
    assert driver.wait(lambda: n.count_subscribers('/push/goal') >= 1 and n.count_publishers('/push/status') >= 1
                       and n.count_publishers('/push/pcom') >= 1 and n.count_publishers('/push/object_state') >= 1,
                       timeout), 'nodes did not come up'


def _accepted_goal(driver, x, y, yaw, timeout=20.0) -> int:
    """Send the goal until the planner has a frame to accept it (nodes may still be starting); its id."""
    deadline = time.monotonic() + timeout
    while True:
        driver.send_goal(x, y, yaw)
        goal_id = driver.goals_sent
        status = driver.wait(lambda: driver.status_of(goal_id), 10.0)
        if not (status and status.outcome == PlannerStatus.OUTCOME_REJECTED
                and 'received yet' in status.reason) or time.monotonic() > deadline:
            return goal_id
        time.sleep(0.5)


def _episode_graph(graphs, planner_params=()) -> Graph:
    """A graph whose driver publishes masks, and the planner has had a frame."""
    graph = graphs.get(planner_params)
    with graph.checked() as driver:
        driver.publishing = True
        assert driver.wait(lambda: driver.valid_states > 0, 20.0)
        # The planner's object pose: it has had a frame (on a loaded machine discovery can take
        # longer than the pause below; the PPE, which publishes nothing before a goal, subscribes to
        # the same topics as early in its start-up)
        assert driver.wait(lambda: driver.poses, 30.0), 'the planner never had a frame'
        time.sleep(1.0)
    return graph


@pytest.mark.ros
@pytest.mark.xdist_group(BAD_GOALS)
@pytest.mark.timeout(150)
def test_bad_goals_rejected_and_failures_reported(graphs):
    graph = graphs.get(BAD_GOAL_PARAMS, fresh=True)
    with graph.checked() as driver:
        driver.send_goal(0.1, 0.0, 0.0)                                   # 1: nothing seen yet: held
        first = driver.wait(lambda: driver.status_of(1), 10.0)
        assert first and first.stage == PlannerStatus.STAGE_IDLE and first.outcome == PlannerStatus.OUTCOME_NONE
        assert first.reason.startswith('goal held: waiting for a camera model')
        driver.mode = 'reject'                     # goal 1 is pursued once the graph is ready ...
        driver.publishing = True
        assert driver.wait(lambda: driver.valid_states > 0, 20.0)
        held = driver.wait(lambda: driver.status_of(1, PlannerStatus.OUTCOME_FAILED), 30.0)
        assert held and 'rejected by the driver' in held.reason   # ... and leaves the object in place
        assert held.cause == PlannerStatus.CAUSE_REJECTED_PUSH
        driver.send_goal(0.1, 0.0, 0.0, frame='map')                      # 2
        driver.send_goal(float('nan'), 0.0, 0.0)                          # 3
        driver.send_goal(0.3, 0.0, 0.0)                                   # 4
        assert driver.wait(lambda: all(driver.status_of(i) for i in (2, 3, 4)), 10.0)
        reasons = {i: driver.status_of(i) for i in (2, 3, 4)}
        assert all(s.outcome == PlannerStatus.OUTCOME_REJECTED and s.stage == PlannerStatus.STAGE_DONE
                   for s in reasons.values())
        assert "frame 'map'" in reasons[2].reason and 'NaN' in reasons[3].reason
        assert 'outside the object workspace' in reasons[4].reason
        assert all(s.cause == PlannerStatus.CAUSE_GOAL_REFUSED for s in reasons.values())

        g5 = _accepted_goal(driver, 0.1, 0.05, 0.5)                       # the driver refuses
        end5 = driver.wait(lambda: driver.status_of(g5, PlannerStatus.OUTCOME_FAILED), 20.0)
        assert end5 and 'rejected by the driver: test driver refuses' in end5.reason
        running = driver.status_of(g5)
        assert running.stage == PlannerStatus.STAGE_TRANSLATE and running.outcome == PlannerStatus.OUTCOME_NONE
        assert running.position_error > 0.1 and end5.total_steps == 0
        assert running.cause == PlannerStatus.CAUSE_NONE and end5.cause == PlannerStatus.CAUSE_REJECTED_PUSH

        driver.mode = 'hold'
        driver.send_goal(0.1, 0.05, 0.5)                                  # no result comes
        end6 = driver.wait(lambda: driver.status_of(driver.goals_sent, PlannerStatus.OUTCOME_FAILED), 20.0)
        assert end6 and 'no PushResult for push' in end6.reason and 'within 2.0 s' in end6.reason
        assert end6.cause == PlannerStatus.CAUSE_TIMEOUT

        driver.drop_result_publisher()                                    # no driver is up
        time.sleep(2.0)                  # the planner's graph loses it
        sent = len(driver.commands)
        driver.send_goal(0.1, 0.05, 0.5)
        end7 = driver.wait(lambda: driver.status_of(driver.goals_sent, PlannerStatus.OUTCOME_FAILED), 20.0)
        assert end7 and 'no driver (no /push/result publisher) within 2.0 s' in end7.reason, end7
        assert end7.cause == PlannerStatus.CAUSE_TIMEOUT and len(driver.commands) == sent


@pytest.mark.ros
@pytest.mark.xdist_group(BAD_GOALS)
@pytest.mark.timeout(150)
def test_masks_that_stop_coming_end_the_episode(graphs):
    graph = _episode_graph(graphs, BAD_GOAL_PARAMS)                    # mask_timeout 4.0 s
    with graph.checked() as driver:
        driver.publishing = False                      # the driver stops publishing masks
        time.sleep(4.5)
        g = _accepted_goal(driver, 0.1, 0.05, 0.5)     # the last frame is still a valid one
        end = driver.wait(lambda: driver.status_of(g, PlannerStatus.OUTCOME_FAILED), 20.0)
        assert end and 'no mask for' in end.reason and 'mask_timeout 4.0 s' in end.reason, end
        assert end.cause == PlannerStatus.CAUSE_TIMEOUT
        assert not driver.commands, 'the planner pushed without a fresh mask'


@pytest.mark.ros
@pytest.mark.xdist_group(EPISODES)
@pytest.mark.timeout(150)
def test_a_mask_measured_again_once_the_camera_is_known_starts_the_episode(graphs):
    """The first mask comes before camera_info (perception rejects it); the driver republishes the
    same mask, same stamp, with the camera model (as the sim does), and perception now measures it:
    a goal must start pushing from that frame, not fail with 'not tracked'."""
    graph = graphs.get(fresh=True)
    with graph.checked() as driver:
        assert driver.wait(lambda: driver.node.count_subscribers('/push/mask') >= 2, 30.0)
        time.sleep(1.0)
        first = mask_to_image(driver.world.render_mask(), driver.node.get_clock().now().to_msg())
        driver.mask_pub.publish(first)
        assert driver.wait(lambda: driver.invalid_states > 0, 20.0), 'perception did not reject the mask'
        time.sleep(1.0)                                # the planner has tracked the rejected state
        driver.mode, driver.republish, driver.publishing = 'hold', first, True
        assert driver.wait(lambda: driver.valid_states > 0, 20.0), 'perception never measured the mask'
        time.sleep(0.5)
        g = _accepted_goal(driver, 0.1, 0.05, 0.5)
        assert driver.wait(lambda: driver.commands, 30.0), driver.status_of(g)
        assert driver.commands[0].goal_id == g
        assert driver.status_of(g, PlannerStatus.OUTCOME_FAILED) is None


@pytest.mark.ros
@pytest.mark.xdist_group(EPISODES)
@pytest.mark.timeout(150)
def test_new_goal_preempts_and_pushes_update_the_pcom(graphs):
    graph = graphs.get()
    with graph.checked() as driver:
        driver.publishing = True
        assert driver.wait(lambda: driver.valid_states > 0, 20.0)
        time.sleep(1.0)
        driver.mode = 'slow'
        g1 = _accepted_goal(driver, 0.1, 0.05, 0.5)                       # its push takes 1.5 s
        assert driver.wait(lambda: driver.commands, 20.0), 'no command for goal 1'
        first_pcom = driver.wait(lambda: driver.pcoms, 10.0)
        assert first_pcom, 'the PPE published no initial PCOM'
        driver.mode = 'execute'
        pcoms_before = len(driver.pcoms)
        driver.send_goal(-0.1, 0.1, 0.0)                                  # preempts g1 mid-push
        g2 = driver.goals_sent
        pre = driver.wait(lambda: driver.status_of(g1, PlannerStatus.OUTCOME_PREEMPTED), 10.0)
        assert pre and pre.reason == f'preempted by goal {g2}' and pre.stage == PlannerStatus.STAGE_DONE
        assert pre.cause == PlannerStatus.CAUSE_PREEMPTED
        # The push in flight ended before goal 2's first push, and goal 2 started (in the planner and
        # the PPE) from the frame after it: its first PCOM is stamped no earlier than that mask.
        assert driver.wait(lambda: len(driver.commands) >= 2 and len(driver.pcoms) > pcoms_before, 20.0)
        held, first = driver.commands[0], driver.commands[1]
        assert driver.times['result', held.id] < driver.times['command', first.id], \
            "goal 2 pushed before goal 1's push in flight ended"
        assert (held.goal_id, first.goal_id) == (g1, g2)
        after_held = stamp_ns(driver.results[0].mask_stamp)
        assert stamp_ns(driver.pcoms[pcoms_before].header.stamp) >= after_held, \
            "the PPE started goal 2 from a frame before goal 1's push in flight"
        # Goal 2 runs: executed pushes, a PCOM per push stamped like the mask after it.
        assert driver.wait(lambda: len(driver.results) >= 2, 30.0), 'goal 2 made no pushes'
        stamps = [r.mask_stamp for r in driver.results[:2]]
        got = driver.wait(lambda: all(any(p.header.stamp == s for p in driver.pcoms) for s in stamps), 10.0)
        assert got, 'no PCOM estimate for the masks after the pushes'
        # Each estimate comes with the PPE's own spread: the same stamp and point, a variance > 0.
        got = driver.wait(lambda: all(any(c.header.stamp == s for c in driver.pcom_covariances)
                                      for s in stamps), 10.0)
        assert got, 'no PCOM covariance for the masks after the pushes'
        for s in stamps:
            p = next(p for p in driver.pcoms if p.header.stamp == s)
            c = next(c for c in driver.pcom_covariances if c.header.stamp == s)
            assert (c.pose.pose.position.x, c.pose.pose.position.y) == (p.point.x, p.point.y)
            assert c.header.frame_id == 'table' and c.pose.covariance[0] == c.pose.covariance[7] > 0
        progress = driver.wait(lambda: [s for s in driver.statuses if s.goal_id == g2 and s.total_steps >= 1], 10.0)
        assert progress and progress[0].stage in (PlannerStatus.STAGE_TRANSLATE, PlannerStatus.STAGE_ORIENT)
        assert all(s.goal.x == pytest.approx(-0.1) for s in progress)
        assert driver.commands[1].id > driver.commands[0].id
        assert np.isfinite(driver.pcoms[-1].point.x) and driver.pcoms[-1].header.frame_id == 'table'


@pytest.mark.ros
@pytest.mark.xdist_group(EPISODES)
@pytest.mark.timeout(150)
def test_a_result_with_an_id_the_planner_did_not_issue_is_ignored(graphs):
    """A REJECTED result for id 1 (left over from an earlier run, whose ids also began at 1) comes
    just before the real result of the first push: the episode must not take it as its own."""
    graph = _episode_graph(graphs)
    with graph.checked() as driver:
        def stale(msg):
            old = PushResult(id=1, status=PushResult.REJECTED, reason='left over from an earlier run')
            old.header.frame_id = 'table'
            driver.result_pub.publish(old)
        driver.before_result = stale
        g = _accepted_goal(driver, 0.1, 0.05, 0.5)
        assert driver.wait(lambda: len(driver.results) >= 2, 30.0), 'the episode stopped pushing'
        assert driver.commands[0].id != 1 and driver.commands[0].goal_id == g
        assert not any('left over' in s.reason for s in driver.statuses), 'the stale result was taken'


@pytest.mark.ros
@pytest.mark.xdist_group(EPISODES)
@pytest.mark.timeout(150)
def test_an_object_moved_between_pushes_ends_the_episode_and_resets_the_ppe(graphs):
    """Right after the first push the world is reset with the object 15 cm away (a /sim/reset, a
    hand): the planner must end the episode FAILED saying so, and the PPE reset."""
    graph = _episode_graph(graphs)
    with graph.checked() as driver:
        def teleport(msg):
            with driver.lock:
                x, y, yaw = driver.world.object_pose()
                driver.world.reset(driver.world.spec, (x + 0.15, y, yaw))
                driver._publish_mask()
        driver.before_result = lambda msg: (setattr(driver, 'before_result', None), teleport(msg))
        g = _accepted_goal(driver, 0.1, 0.05, 0.5)
        end = driver.wait(lambda: driver.status_of(g, PlannerStatus.OUTCOME_FAILED), 30.0)
        assert end and 'moved by something else' in end.reason, end
        assert end.cause == PlannerStatus.CAUSE_DISTURBED
        assert len(driver.commands) == 1, 'the planner pushed on toward the old goal mask'
        ppe_line = driver.wait(lambda: next((line for line in graph.log('ppe').splitlines()
                                             if f'goal {g} failed (the object moved' in line), None), 10.0)
        assert ppe_line and 'PPE reset' in ppe_line, ppe_line


def test_every_planner_config_field_is_a_documented_parameter():
    import dataclasses
    from push_planner.nodes.planner_node import CONFIG_DOCS
    from push_planner.planning.two_stage import PlannerConfig
    assert set(CONFIG_DOCS) == {f.name for f in dataclasses.fields(PlannerConfig)}


def test_the_cause_codes_are_the_messages_constants():
    """planning.causes, PlannerStatus.CAUSE_* and PushToPose.Result.CAUSE_*: the same names and numbers."""
    from push_msgs.action import PushToPose
    from push_planner.planning import causes
    ours = {k: v for k, v in vars(causes).items() if k.startswith('CAUSE_')}
    for msg in (PlannerStatus, PushToPose.Result):
        assert {k: getattr(msg, k) for k in dir(msg) if k.startswith('CAUSE_')} == ours, msg
    assert len(set(ours.values())) == len(ours) and ours['CAUSE_NONE'] == 0
