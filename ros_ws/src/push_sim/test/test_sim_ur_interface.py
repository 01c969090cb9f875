"""The sim with interface:=ur over DDS: ur_robot_driver's trajectory controllers, status topics and
the fault services, and the camera side kept (one sim process for the module)."""
import math
import time

import numpy as np
import pytest
import rclpy
from action_msgs.msg import GoalStatus
from builtin_interfaces.msg import Duration, Time
from control_msgs.action import FollowJointTrajectory
from rclpy.action import ActionClient
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import Bool, Float64
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectoryPoint

import driver_conformance as dc
from push_msgs.srv import GetGroundTruth, ResetEpisode, SetSpeedScaling
from push_sim.arm import HOME, JOINT_NAMES
from ros_helpers import sim_command, sim_env

DOMAIN_ID = 210
pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]
CONTROLLERS = ('scaled_joint_trajectory_controller', 'joint_trajectory_controller',
               'passthrough_trajectory_controller')
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
DELTA = np.array([0.15, 0.1, -0.1, 0.1, 0.1, -0.2])      # rad: a small move near HOME


class Probe:
    """The test's node: records what the sim publishes, sends goals and calls services."""

    def __init__(self):
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=DOMAIN_ID)
        self.node = rclpy.create_node('ur_interface_probe', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.joints, self.masks, self.scaling, self.program = [], [], [], []
        n = self.node
        n.create_subscription(JointState, '/joint_states',
                              lambda m: self.joints.append((time.monotonic(), m)), 10)
        n.create_subscription(Image, '/push/mask', self.masks.append, 10)
        n.create_subscription(Float64, '/speed_scaling_state_broadcaster/speed_scaling',
                              lambda m: self.scaling.append(m.data), 10)
        n.create_subscription(Bool, '/io_and_status_controller/robot_program_running',
                              lambda m: self.program.append(m.data), LATCHED)
        self.clients = {c: ActionClient(n, FollowJointTrajectory, f'/{c}/follow_joint_trajectory')
                        for c in CONTROLLERS}

    def spin_until(self, predicate, timeout: float) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if predicate():
                return True
            self.executor.spin_once(timeout_sec=0.02)
        return bool(predicate())

    def wait(self, future, timeout: float = 20.0):
        assert self.spin_until(future.done, timeout), 'no answer in time'
        return future.result()

    def call(self, srv_type, name: str, request=None):
        client = self.node.create_client(srv_type, name)
        try:
            assert client.wait_for_service(timeout_sec=10.0), f'{name} not available'
            return self.wait(client.call_async(request or srv_type.Request()))
        finally:
            self.node.destroy_client(client)

    def q(self) -> np.ndarray:
        """The latest /joint_states positions in the arm's joint order."""
        n = len(self.joints)
        assert self.spin_until(lambda: len(self.joints) > n, 5.0), 'no /joint_states'
        msg = self.joints[-1][1]
        return np.array([msg.position[list(msg.name).index(j)] for j in JOINT_NAMES])

    def send(self, points, controller=CONTROLLERS[0], names=JOINT_NAMES, feedback=None):
        """Send a goal of [(time s, positions)] (header stamp zero); the goal handle."""
        goal = FollowJointTrajectory.Goal()
        goal.trajectory.joint_names = list(names)
        for t, q in points:
            goal.trajectory.points.append(JointTrajectoryPoint(
                positions=[float(v) for v in q],
                time_from_start=Duration(sec=int(t), nanosec=int((t % 1) * 1e9))))
        client = self.clients[controller]
        assert client.wait_for_server(timeout_sec=10.0), f'no {controller} action server'
        return self.wait(client.send_goal_async(goal, feedback_callback=feedback))

    def result(self, handle, timeout: float = 30.0):
        response = self.wait(handle.get_result_async(), timeout)
        return response.status, response.result

    def set_scaling(self, percent: float) -> None:
        r = self.call(SetSpeedScaling, '/sim/set_speed_scaling', SetSpeedScaling.Request(percent=percent))
        assert r.success, r.message
        assert self.spin_until(lambda: self.scaling and self.scaling[-1] == percent, 5.0)

    def close(self) -> None:
        self.node.destroy_node()
        self.executor.shutdown()
        rclpy.shutdown(context=self.context)


@pytest.fixture(scope='module')
def sim():
    proc = dc.start_driver(sim_command('interface:=ur', 'seed:=3'), DOMAIN_ID,
                           env={**sim_env(), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'})
    probe = None
    try:
        probe = Probe()
        assert probe.spin_until(lambda: probe.joints and probe.masks and probe.program, 30.0), \
            'the sim did not come up'
        yield probe
    finally:
        if probe is not None:
            probe.close()
        print(dc.stop_driver(proc)[-3000:])


@pytest.fixture
def probe(sim):
    """The module's probe with the program running at full speed after each test."""
    yield sim
    sim.call(Trigger, '/sim/start_program')
    sim.set_scaling(100.0)


def _long_goal(probe, controller=CONTROLLERS[0], feedback=None):
    """A slow 40 s trajectory from the joints now; returns (goal handle, feedback list)."""
    received = [] if feedback is None else feedback
    q0 = probe.q()
    handle = probe.send([(0.0, q0), (40.0, q0 + DELTA)], controller, feedback=received.append)
    assert handle.accepted
    assert probe.spin_until(lambda: received, 10.0), 'no feedback'
    return handle, received


def test_topics_types_and_rates(probe):
    types = dict(probe.node.get_topic_names_and_types())
    assert types['/io_and_status_controller/robot_program_running'] == ['std_msgs/msg/Bool']
    assert types['/speed_scaling_state_broadcaster/speed_scaling'] == ['std_msgs/msg/Float64']
    assert types['/joint_states'] == ['sensor_msgs/msg/JointState']
    assert probe.node.count_publishers('/push/result') == 0
    assert probe.node.count_subscribers('/push/command') == 0
    assert probe.program[-1] is True
    assert probe.spin_until(lambda: len(probe.scaling) >= 5, 5.0) and probe.scaling[-1] == 100.0
    assert list(probe.joints[-1][1].name) == list(JOINT_NAMES)
    n, t0 = len(probe.joints), time.monotonic()
    probe.spin_until(lambda: False, 2.0)
    # 30 Hz nominal; a loose bound, so that a loaded machine does not fail it
    assert (len(probe.joints) - n) / (time.monotonic() - t0) >= 20.0


@pytest.mark.parametrize('controller', CONTROLLERS)
def test_each_controller_follows_a_trajectory(probe, controller):
    q0 = probe.q()
    sign = 1.0 if np.all(np.abs(q0 - HOME) < 0.05) else -1.0     # out from HOME and back
    target = q0 + sign * DELTA
    feedback = []
    handle = probe.send([(0.0, q0), (0.8, (q0 + target) / 2), (1.6, target)], controller,
                        feedback=feedback.append)
    assert handle.accepted
    status, result = probe.result(handle)
    assert status == GoalStatus.STATUS_SUCCEEDED and result.error_code == 0, result.error_string
    np.testing.assert_allclose(probe.q(), target, atol=0.01)
    assert feedback and list(feedback[-1].feedback.joint_names) == list(JOINT_NAMES)


def test_wrong_joint_names_end_invalid_joints(probe):
    names = ['bogus_joint', *JOINT_NAMES[1:]]
    handle = probe.send([(1.0, probe.q())], names=names)
    status, result = probe.result(handle)
    assert status == GoalStatus.STATUS_ABORTED
    assert result.error_code == FollowJointTrajectory.Result.INVALID_JOINTS
    assert 'bogus_joint' in result.error_string
    far = probe.send([(1.0, probe.q() + 0.5)])
    status, result = probe.result(far)
    assert result.error_code == FollowJointTrajectory.Result.INVALID_GOAL
    assert 'first point' in result.error_string


def test_goals_are_refused_while_the_program_is_stopped(probe):
    assert probe.call(Trigger, '/sim/stop_program').success
    assert probe.spin_until(lambda: probe.program[-1] is False, 5.0)
    q0 = probe.q()
    assert not probe.send([(0.5, q0)]).accepted
    assert probe.call(Trigger, '/sim/start_program').success
    assert probe.spin_until(lambda: probe.program[-1] is True, 5.0)
    handle = probe.send([(0.5, q0)])
    assert handle.accepted and probe.result(handle)[0] == GoalStatus.STATUS_SUCCEEDED


def test_a_program_stop_mid_trajectory_aborts_it(probe):
    handle, _ = _long_goal(probe)
    assert probe.call(Trigger, '/sim/stop_program').success
    status, result = probe.result(handle)
    assert status == GoalStatus.STATUS_ABORTED
    assert result.error_code == FollowJointTrajectory.Result.PATH_TOLERANCE_VIOLATED
    assert 'program stopped' in result.error_string
    held = probe.q()
    probe.spin_until(lambda: False, 0.3)
    np.testing.assert_allclose(probe.q(), held, atol=2e-3)                 # the arm holds


def test_speed_scaling_zero_holds_the_arm_until_it_is_back(probe):
    probe.set_scaling(0.0)
    q0 = probe.q()
    target = q0 + DELTA
    handle = probe.send([(0.0, q0), (1.5, target)])
    assert handle.accepted
    probe.spin_until(lambda: False, 0.2)
    n = len(probe.joints)
    probe.spin_until(lambda: False, 1.0)
    held = np.array([m.position for _, m in probe.joints[n:]])
    assert len(held) >= 20 and np.ptp(held, axis=0).max() < 1e-3          # paused, not moving
    assert not handle.get_result_async().done()
    probe.set_scaling(100.0)
    status, result = probe.result(handle)
    assert status == GoalStatus.STATUS_SUCCEEDED, result.error_string
    np.testing.assert_allclose(probe.q(), target, atol=0.01)


def test_a_protective_stop_aborts_and_pauses_the_program(probe):
    handle, _ = _long_goal(probe)
    assert probe.call(Trigger, '/sim/protective_stop').success
    status, result = probe.result(handle)
    assert status == GoalStatus.STATUS_ABORTED and 'protective stop' in result.error_string
    assert probe.spin_until(lambda: probe.program[-1] is False and probe.scaling[-1] == 0.0, 5.0)
    assert not probe.send([(0.5, probe.q())]).accepted
    assert probe.call(Trigger, '/sim/start_program').success
    assert probe.spin_until(lambda: probe.program[-1] is True and probe.scaling[-1] == 100.0, 5.0)


def test_a_newer_goal_preempts_and_a_cancel_holds(probe):
    first, _ = _long_goal(probe)
    q = probe.q()
    second = probe.send([(0.0, q), (0.5, q)], CONTROLLERS[1])
    assert second.accepted
    status, result = probe.result(first)
    assert status == GoalStatus.STATUS_ABORTED and 'preempted' in result.error_string
    assert probe.result(second)[0] == GoalStatus.STATUS_SUCCEEDED
    third, _ = _long_goal(probe)
    assert probe.wait(third.cancel_goal_async()).goals_canceling
    status, result = probe.result(third)
    assert status == GoalStatus.STATUS_CANCELED
    held = probe.q()
    probe.spin_until(lambda: False, 0.3)
    np.testing.assert_allclose(probe.q(), held, atol=2e-3)


def test_masks_are_rendered_afresh_and_name_the_ground_truth(probe):
    n = len(probe.masks)
    assert probe.spin_until(lambda: len(probe.masks) >= n + 3, 5.0)
    stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in probe.masks[n:]]
    assert np.all(np.diff(stamps) > 0.3)                                   # fresh, at 2 Hz
    q0, n = probe.q(), len(probe.masks)
    handle = probe.send([(0.0, q0), (0.5, q0 + DELTA)])
    assert probe.result(handle)[0] == GoalStatus.STATUS_SUCCEEDED
    done = time.time()
    assert probe.spin_until(lambda: len(probe.masks) > n, 2.0)             # right after it
    mask = probe.masks[-1]
    truth = probe.call(GetGroundTruth, '/sim/ground_truth',
                       GetGroundTruth.Request(mask_stamp=mask.header.stamp))
    now = probe.call(GetGroundTruth, '/sim/ground_truth')
    assert truth.success and now.success, truth.message
    assert truth.pose == now.pose                                          # at rest since
    assert abs(mask.header.stamp.sec + mask.header.stamp.nanosec * 1e-9 - done) < 2.0
    unknown = probe.call(GetGroundTruth, '/sim/ground_truth',
                         GetGroundTruth.Request(mask_stamp=Time(sec=1)))
    assert not unknown.success and 'no camera frame' in unknown.message


def test_a_reset_aborts_the_running_trajectory(probe):
    handle, _ = _long_goal(probe)
    reset = probe.call(ResetEpisode, '/sim/reset', ResetEpisode.Request(object_name='arrow'))
    assert reset.success, reset.message
    status, result = probe.result(handle)
    assert status == GoalStatus.STATUS_ABORTED and 'reset' in result.error_string
    np.testing.assert_allclose(probe.q(), HOME, atol=1e-3)
    assert math.isfinite(reset.pose.position.x)
