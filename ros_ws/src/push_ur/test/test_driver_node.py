"""The push_ur driver node over DDS against a fake UR robot in this process.

The fake robot publishes what ur_robot_driver publishes (robot_program_running, speed scaling in
percent, /joint_states with the tf_prefix) and a camera (a 6 cm square on the table in a top-down
mask), and serves FollowJointTrajectory on the driver's controller; what its server does with a
goal is set per test: succeed, reject, abort with PATH_TOLERANCE_VIOLATED, or never answer
(until cancelled). The driver runs with controller:=joint_trajectory_controller and
tf_prefix:=ur_, so the goals prove both parameters; a second server on the default controller
must get none.
"""
import math
import os
import pathlib
import sys
import threading
import time

import numpy as np
import pytest
import rclpy
import rclpy.duration
from control_msgs.action import FollowJointTrajectory
from geometry_msgs.msg import PoseStamped
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, Image, JointState
from std_msgs.msg import Bool, Float64
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import MarkerArray

from push_msgs.msg import PushCommand, PushResult
from push_msgs.srv import ResetEpisode
from push_perception.command_id import CommandIds
from push_perception.geometry import CameraModel
from push_perception.qos import LATCHED, RELIABLE
from push_perception.ros_io import camera_info_msg, mask_to_image

REPO = pathlib.Path(__file__).resolve().parents[4]
sys.path.insert(0, str(REPO / 'tests'))
from support.processes import Processes, stop  # noqa: E402

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]
DOMAIN_ID, DRY_DOMAIN_ID = 203, 204
SRC = REPO / 'ros_ws' / 'src'
JOINTS = ('shoulder_pan_joint', 'shoulder_lift_joint', 'elbow_joint', 'wrist_1_joint',
          'wrist_2_joint', 'wrist_3_joint')
PARKED = [0.0, -2.3, 1.4, -0.671, -1.5708, 0.0]
PREFIX = 'ur_'
K = [[400.0, 0.0, 160.0], [0.0, 400.0, 120.0], [0.0, 0.0, 1.0]]
CAMERA_XYZ, CAMERA_XYZW = (0.0, 0.0, 1.0), (1.0, 0.0, 0.0, 0.0)   # 1 m above the table, looking down
SQUARE_CENTRE, SQUARE_HALF = np.array([0.10, 0.0]), 0.03
GOOD = ((0.0, 0.0), (0.05, 0.0))          # 4 cm short of the square's left face: touches nothing
DRIVER_PARAMS = ['controller:=joint_trajectory_controller', f'tf_prefix:={PREFIX}', 'queue_depth:=2',
                 'server_timeout:=2.0', 'result_margin:=1.0', 'speed_scaling_timeout:=1.5',
                 'settle_time:=0.1', 'mask_timeout:=2.0', 'joint_speed:=3.0', 'max_command_age:=3.0']


def square_mask() -> np.ndarray:
    camera = CameraModel(K, 320, 240, CAMERA_XYZ, CAMERA_XYZW)
    v, u = np.mgrid[0:240, 0:320]
    xy = camera.pixels_to_table(np.stack([u.ravel() + 0.0, v.ravel() + 0.0], axis=1))
    inside = np.all(np.abs(xy - SQUARE_CENTRE) <= SQUARE_HALF, axis=1)
    return (inside.reshape(240, 320) * 255).astype(np.uint8)


class FakeRobot(Node):
    """ur_robot_driver's topics and trajectory servers, a camera, and a recorder of results."""

    def __init__(self, context):
        super().__init__('fake_ur_robot', context=context)
        group = ReentrantCallbackGroup()
        self.mode = 'succeed'
        self.goals, self.default_goals, self.cancels = [], [], []
        self.executing = 0
        self.results, self.trajectories, self.markers, self.joint_msgs = [], [], [], []
        self.joints = list(PARKED)
        self.publish_joints = self.camera_on = True
        self._mask = square_mask()
        self.program_pub = self.create_publisher(Bool, '/io_and_status_controller/robot_program_running', LATCHED)
        self.scaling_pub = self.create_publisher(Float64, '/speed_scaling_state_broadcaster/speed_scaling', 10)
        self.joint_pub = self.create_publisher(JointState, '/joint_states', 10)
        self.mask_pub = self.create_publisher(Image, '/push/mask', RELIABLE)
        self.info_pub = self.create_publisher(CameraInfo, '/push/camera_info', RELIABLE)
        self.pose_pub = self.create_publisher(PoseStamped, '/push/camera_pose', LATCHED)
        self.command_pub = self.create_publisher(PushCommand, '/push/command', RELIABLE)
        self.create_subscription(PushResult, '/push/result', self.results.append, RELIABLE,
                                 callback_group=group)
        self.create_subscription(JointTrajectory, '/push_ur/planned_trajectory',
                                 self.trajectories.append, RELIABLE, callback_group=group)
        self.create_subscription(MarkerArray, '/push_ur/tip_path', self.markers.append, RELIABLE,
                                 callback_group=group)
        self.create_subscription(JointState, '/joint_states', self.joint_msgs.append, 10,
                                 callback_group=group)
        self.server = self._server('/joint_trajectory_controller/follow_joint_trajectory', group)
        self.default_server = ActionServer(
            self, FollowJointTrajectory, '/scaled_joint_trajectory_controller/follow_joint_trajectory',
            lambda h: self.default_goals.append(h.request) or h.abort() or FollowJointTrajectory.Result(),
            callback_group=group)
        self.create_timer(0.05, self._tick, callback_group=group)
        self.create_timer(0.2, self._camera, callback_group=group)
        self.ids = CommandIds()
        pose = PoseStamped()
        pose.header.frame_id = 'table'
        pose.header.stamp = self.get_clock().now().to_msg()
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = CAMERA_XYZ
        o = pose.pose.orientation
        o.x, o.y, o.z, o.w = CAMERA_XYZW
        self.pose_pub.publish(pose)

    def _server(self, name, group) -> ActionServer:
        return ActionServer(self, FollowJointTrajectory, name, self._execute, callback_group=group,
                            goal_callback=self._on_goal,
                            cancel_callback=lambda h: self.cancels.append(h) or CancelResponse.ACCEPT)

    def _on_goal(self, request) -> GoalResponse:
        self.goals.append(request)
        return GoalResponse.REJECT if self.mode == 'reject' else GoalResponse.ACCEPT

    def _execute(self, handle):
        self.executing += 1
        result = FollowJointTrajectory.Result()
        if self.mode == 'abort':
            result.error_code = FollowJointTrajectory.Result.PATH_TOLERANCE_VIOLATED
            result.error_string = 'shoulder_lift_joint off the path by 0.2 rad'
            handle.abort()
            return result
        if self.mode == 'hang':
            while not handle.is_cancel_requested:
                time.sleep(0.02)
            handle.canceled()
            return result
        time.sleep(0.5 if self.mode == 'slow' else 0.1)
        self.joints = list(handle.request.trajectory.points[-1].positions)
        handle.succeed()
        return result

    def _tick(self) -> None:
        if self.publish_joints:
            msg = JointState(name=[PREFIX + n for n in JOINTS], position=list(self.joints))
            msg.header.stamp = self.get_clock().now().to_msg()
            self.joint_pub.publish(msg)

    def _camera(self) -> None:
        if not self.camera_on:
            return
        stamp = self.get_clock().now().to_msg()
        self.mask_pub.publish(mask_to_image(self._mask, stamp))
        self.info_pub.publish(camera_info_msg(K, 320, 240, stamp))

    def program(self, running: bool) -> None:
        self.program_pub.publish(Bool(data=running))

    def scaling(self, percent: float) -> None:
        self.scaling_pub.publish(Float64(data=float(percent)))

    def send(self, start, end, speed=0.0, age=0.0, frame='table', stamp=None) -> PushCommand:
        msg = PushCommand(id=self.ids.next(), goal_id=5, speed=float(speed))
        msg.header.frame_id = frame
        msg.header.stamp = stamp or (self.get_clock().now() - rclpy.duration.Duration(
            nanoseconds=int(age * 1e9))).to_msg()
        msg.start.x, msg.start.y = map(float, start)
        msg.end.x, msg.end.y = map(float, end)
        self.command_pub.publish(msg)
        return msg

    def result_for(self, msg: PushCommand, timeout: float = 30.0) -> PushResult:
        """The one result for the command (waits a little more to catch a second one)."""
        assert wait_for(lambda: any(r.id == msg.id for r in self.results), timeout), \
            f'no result for command {msg.id} within {timeout} s'
        time.sleep(0.3)
        mine = [r for r in self.results if r.id == msg.id]
        assert len(mine) == 1, f'{len(mine)} results for command {msg.id}'
        r = mine[0]
        assert (r.goal_id, r.command_stamp, str(r.start), str(r.end)) == \
            (msg.goal_id, msg.header.stamp, str(msg.start), str(msg.end)), \
            'the result must echo the command'      # (str: NaN == NaN)
        return r


def wait_for(predicate, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.02)
    return bool(predicate())


def driver_command(*params) -> list:
    args = []
    for p in params:
        args += ['-p', p]
    return [sys.executable, '-m', 'push_ur.driver_node', '--ros-args', *args]


class DriverProcesses(Processes):
    """Processes whose PYTHONPATH finds push_ur and push_perception in this checkout."""

    @property
    def env(self) -> dict:
        env = super().env
        paths = [str(SRC / 'push_ur'), str(SRC / 'push_perception'), env.get('PYTHONPATH', '')]
        return {**env, 'PYTHONPATH': os.pathsep.join(p for p in paths if p)}


class Session:
    """A driver process (its output in `log`) and the fake robot on one domain."""

    def __init__(self, domain_id: int, log: pathlib.Path, *params):
        self.log = log
        self.procs = DriverProcesses(domain_id)
        self.proc = self.procs.start(driver_command(*params), log=str(log))
        self.last_reset = time.monotonic()         # the driver's start counts as a reset
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.robot = FakeRobot(self.context)
        self.executor = MultiThreadedExecutor(num_threads=4, context=self.context)
        self.executor.add_node(self.robot)
        self._spin = threading.Thread(target=self.executor.spin, daemon=True)
        self._spin.start()

    def wait_ready(self, timeout: float = 120.0) -> None:
        """Until the driver takes commands (it compiles its kinematics first)."""
        assert wait_for(lambda: 'taking commands' in self.log.read_text(), timeout), \
            f'the driver did not get ready:\n{self.log.read_text()[-3000:]}'
        robot = self.robot
        assert wait_for(lambda: robot.count_subscribers('/push/command') >= 1 and all(
            pub.get_subscription_count() >= 1 for pub in (robot.program_pub, robot.mask_pub,
                                                          robot.info_pub, robot.pose_pub)), 10.0)
        time.sleep(0.5)                             # the latched and the periodic ones arrive

    def close(self) -> str:
        self.executor.shutdown()
        self._spin.join(timeout=5.0)        # its last spin_once must not meet a shut-down context
        self.robot.destroy_node()
        rclpy.shutdown(context=self.context)
        self.procs.__exit__(None, None, None)
        return self.log.read_text()


@pytest.fixture(scope='module')
def session(tmp_path_factory):
    s = Session(DOMAIN_ID, tmp_path_factory.mktemp('push_ur') / 'driver.log', *DRIVER_PARAMS)
    try:
        s.robot.program(True)
        s.robot.scaling(100.0)
        s.wait_ready()
        assert wait_for(lambda: 'on the object' in s.robot.result_for(
            s.robot.send((0.1, 0.0), (0.15, 0.0)), 5.0).reason, 20.0), 'the driver hears nothing'
        yield s
    finally:
        print(s.close()[-4000:])


@pytest.fixture
def robot(session):
    r = session.robot
    r.mode, r.joints, r.publish_joints, r.camera_on = 'succeed', list(PARKED), True, True
    r.program(True)
    r.scaling(100.0)
    time.sleep(0.2)
    yield r
    assert session.proc.poll() is None, 'the driver died'


def test_base_pose_is_the_sims_base():
    """The default base_xyz/base_rpy are the sim's `base`; rpy turns about x, then y, then z."""
    from push_ur.driver_node import PARAMETERS, base_pose
    from push_ur.push_motion import SIM_BASE_IN_TABLE
    T = base_pose(PARAMETERS['base_xyz'][0], PARAMETERS['base_rpy'][0])
    assert np.allclose(T, SIM_BASE_IN_TABLE, atol=1e-12)
    a, b, c = 0.1, -0.2, 0.3
    rx = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
    rz = np.array([[math.cos(c), -math.sin(c), 0], [math.sin(c), math.cos(c), 0], [0, 0, 1]])
    assert np.allclose(base_pose((0, 0, 0), (a, b, c))[:3, :3], rz @ ry @ rx)


def goals_during(robot, fn):
    """(fn's return value, goals the fake server received meanwhile)."""
    n = len(robot.goals)
    out = fn()
    return out, robot.goals[n:]


def test_executes_with_prefixed_joints_on_the_chosen_controller(robot):
    n_default = len(robot.default_goals)
    cmd = robot.send(*GOOD)
    r, goals = goals_during(robot, lambda: robot.result_for(cmd))
    assert r.status == PushResult.EXECUTED and r.reason == ''
    assert len(goals) == 1, f'{len(goals)} goals for one command'
    trajectory = goals[0].trajectory
    assert trajectory.joint_names == [PREFIX + n for n in JOINTS]
    assert (trajectory.header.stamp.sec, trajectory.header.stamp.nanosec) == (0, 0)
    assert len(trajectory.points) > 10
    assert trajectory.points[-1].positions.tolist() == pytest.approx(PARKED, abs=1e-6)
    assert len(robot.default_goals) == n_default, 'a goal went to the default controller'
    mask_ns = r.mask_stamp.sec * 10**9 + r.mask_stamp.nanosec
    result_ns = r.header.stamp.sec * 10**9 + r.header.stamp.nanosec
    assert 0 < result_ns - mask_ns < 1.0e9, 'mask_stamp: a mask from just before the result'
    assert r.duration > 0


def test_no_mask_after_the_push_gives_a_zero_mask_stamp(robot):
    time.sleep(0.3)
    robot.camera_on = False                    # the driver keeps the last mask for its checks
    r = robot.result_for(robot.send(*GOOD))
    assert r.status == PushResult.EXECUTED and r.reason == '', r.reason
    assert (r.mask_stamp.sec, r.mask_stamp.nanosec) == (0, 0)
    assert r.duration >= 2.0                   # it waited mask_timeout for one


def test_planned_trajectory_and_tip_path_published(robot):
    n_traj, n_markers = len(robot.trajectories), len(robot.markers)
    assert robot.result_for(robot.send(*GOOD)).status == PushResult.EXECUTED
    assert wait_for(lambda: len(robot.trajectories) > n_traj and len(robot.markers) > n_markers, 5.0)
    line = robot.markers[-1].markers[0]
    assert line.header.frame_id == 'table' and line.type == line.LINE_STRIP
    tip = np.array([[p.x, p.y, p.z] for p in line.points])
    push = tip[np.abs(tip[:, 2] - 0.005) < 1e-4]                 # the tip at pushing height
    assert len(push) > 5 and np.allclose(push[:, 1], 0.0, atol=1e-4)
    assert push[:, 0].min() == pytest.approx(0.0, abs=1e-3) and push[:, 0].max() == pytest.approx(0.05, abs=1e-3)


@pytest.mark.parametrize('kind, fields, words', [
    ('stale', {'age': 4.0}, 'stale: stamped 4.'),          # 4.0 s + the time it took to arrive
    ('future', {'age': -5.0}, 'in the future'),
    ('unstamped', {'stamp': 'zero'}, 'unstamped command'),
    ('frame', {'frame': 'map'}, "frame 'map' is not 'table'")])
def test_stale_commands_rejected(session, robot, kind, fields, words):
    # a command stamped before the driver's start or last reset is refused for that instead
    time.sleep(max(0.0, session.last_reset + 5.0 - time.monotonic()))
    if fields.get('stamp') == 'zero':
        fields = {'stamp': PushCommand().header.stamp}
    r, goals = goals_during(robot, lambda: robot.result_for(robot.send(*GOOD, **fields)))
    assert r.status == PushResult.REJECTED and words in r.reason, r.reason
    assert not r.world_reset and not goals


@pytest.mark.parametrize('start, end, speed, words', [
    ((math.nan, 0.0), (0.05, 0.0), 0.0, 'NaN or infinite'),
    ((0.0, 0.0), (0.0005, 0.0), 0.0, 'zero length segment'),
    ((0.0, 0.3), (0.0, 0.4), 0.0, 'end (0.000, 0.400) outside the workspace'),
    ((0.0, 0.0), (0.05, 0.0), 0.5, 'speed 0.5 m/s outside [0.005, 0.2] m/s'),
    ((0.09, 0.0), (0.12, 0.0), 0.0, 'on the object'),
    ((0.067, 0.0), (0.09, 0.0), 0.0, 'mm from the object')])
def test_segment_rejected_before_anything_moves(robot, start, end, speed, words):
    r, goals = goals_during(robot, lambda: robot.result_for(robot.send(start, end, speed)))
    assert r.status == PushResult.REJECTED and words in r.reason, r.reason
    assert not goals


def test_motion_error_rejected(robot):
    robot.joints = PARKED[:2] + [3.3] + PARKED[3:]         # elbow beyond its +-pi limit
    time.sleep(0.3)
    r, goals = goals_during(robot, lambda: robot.result_for(robot.send(*GOOD)))
    assert r.status == PushResult.REJECTED and 'cannot plan the push' in r.reason \
        and 'outside the joint limits' in r.reason, r.reason
    assert not goals


def test_program_not_running_rejected(robot):
    robot.program(False)
    time.sleep(0.3)
    r, goals = goals_during(robot, lambda: robot.result_for(robot.send(*GOOD)))
    assert r.status == PushResult.REJECTED and 'robot program not running' in r.reason, r.reason
    assert not goals


def test_controller_rejects_goal(robot):
    robot.mode = 'reject'
    r, goals = goals_during(robot, lambda: robot.result_for(robot.send(*GOOD)))
    assert r.status == PushResult.REJECTED and 'rejected the goal' in r.reason, r.reason
    assert len(goals) == 1


def test_path_tolerance_violated_fails(robot):
    robot.mode = 'abort'
    r, goals = goals_during(robot, lambda: robot.result_for(robot.send(*GOOD)))
    assert r.status == PushResult.FAILED, r.reason
    assert 'PATH_TOLERANCE_VIOLATED (-4): shoulder_lift_joint off the path by 0.2 rad' in r.reason
    assert len(goals) == 1


def test_program_stop_mid_trajectory_cancels(robot):
    robot.mode = 'hang'
    n = len(robot.cancels)
    cmd = robot.send(*GOOD)
    assert wait_for(lambda: robot.goals and robot.goals[-1].trajectory.points, 10.0)
    time.sleep(0.5)
    robot.program(False)
    r = robot.result_for(cmd)
    assert r.status == PushResult.FAILED and 'robot program stopped during the push' in r.reason, r.reason
    assert len(robot.cancels) == n + 1


def test_speed_scaling_zero_too_long_cancels(robot):
    robot.mode = 'hang'
    n = len(robot.cancels)
    cmd = robot.send(*GOOD)
    time.sleep(0.5)
    robot.scaling(0.0)
    t0 = time.monotonic()
    r = robot.result_for(cmd)
    assert r.status == PushResult.FAILED and 'speed scaling at 0' in r.reason, r.reason
    assert 1.4 < time.monotonic() - t0 < 6.0
    assert len(robot.cancels) == n + 1


def test_controller_never_answers_times_out(robot):
    robot.mode = 'hang'
    n = len(robot.cancels)
    r = robot.result_for(robot.send(*GOOD), 60.0)
    assert r.status == PushResult.FAILED and 'controller did not answer within' in r.reason, r.reason
    assert len(robot.cancels) == n + 1


def test_queue_full_and_no_command_twice(robot):
    robot.mode = 'slow'                         # 0.5 s per goal
    n = len(robot.goals)
    cmds = [robot.send(*GOOD) for _ in range(6)]
    results = [robot.result_for(c) for c in cmds]
    executed = [r for r in results if r.status == PushResult.EXECUTED]
    refused = [r for r in results if r.status != PushResult.EXECUTED]
    assert refused and all(r.status == PushResult.REJECTED and 'command queue full' in r.reason
                           for r in refused), [r.reason for r in refused]
    assert 1 <= len(executed) <= 3                    # queue_depth 2 + the one in flight
    assert len(robot.goals) - n == len(executed), 'goals sent != commands executed'


def test_no_action_server_rejected(session, robot):
    robot.server.destroy()
    time.sleep(1.0)                 # the driver's graph forgets the server
    try:
        r, goals = goals_during(robot, lambda: robot.result_for(robot.send(*GOOD)))
        assert r.status == PushResult.REJECTED and 'no action server' in r.reason \
            and 'joint_trajectory_controller' in r.reason, r.reason
    finally:
        robot.server = robot._server('/joint_trajectory_controller/follow_joint_trajectory',
                                     ReentrantCallbackGroup())


def test_reset_refuses_older_and_queued_commands(session, robot):
    client = robot.create_client(ResetEpisode, '/push_ur/reset')
    try:
        assert client.wait_for_service(timeout_sec=10.0)
        old = robot.get_clock().now().to_msg()
        robot.mode = 'slow'
        n = len(robot.goals)
        running, waiting = robot.send(*GOOD), robot.send(*GOOD)
        assert wait_for(lambda: len(robot.goals) > n, 10.0), 'the first push did not start'
        future = client.call_async(ResetEpisode.Request())
        assert wait_for(future.done, 20.0), 'the reset did not answer'
        session.last_reset = time.monotonic()
        assert future.result().success and 'marked reset' in future.result().message
        first = robot.result_for(running)
        assert first.status == PushResult.EXECUTED, first.reason       # the push in flight ends
        queued = robot.result_for(waiting)
        assert queued.status == PushResult.REJECTED and queued.world_reset, queued.reason
        late = robot.result_for(robot.send(*GOOD, stamp=old))
        assert late.status == PushResult.REJECTED and late.world_reset and 'before the last reset' in late.reason
        fresh = robot.result_for(robot.send(*GOOD))
        assert fresh.status == PushResult.EXECUTED and not fresh.world_reset
    finally:
        robot.destroy_client(client)


def test_not_ready_and_dry_run(tmp_path):
    """A fresh dry-run driver: nothing heard, no joint states, then a plan and nothing moved."""
    s = Session(DRY_DOMAIN_ID, tmp_path / 'driver.log', *DRIVER_PARAMS, 'dry_run:=true')
    robot = s.robot
    try:
        robot.publish_joints = False
        s.wait_ready()
        r = robot.result_for(robot.send(*GOOD))
        assert r.status == PushResult.REJECTED and 'nothing heard on' in r.reason, r.reason
        robot.program(True)
        time.sleep(0.5)
        r = robot.result_for(robot.send(*GOOD))
        assert r.status == PushResult.REJECTED and 'no /joint_states' in r.reason, r.reason
        robot.publish_joints = True
        time.sleep(0.5)
        before = len(robot.joint_msgs)
        r = robot.result_for(robot.send(*GOOD), 90.0)
        assert r.status == PushResult.REJECTED and r.reason.startswith('dry run: planned'), r.reason
        assert wait_for(lambda: robot.trajectories and robot.markers, 5.0)
        assert robot.trajectories[-1].joint_names == [PREFIX + n for n in JOINTS]
        assert not robot.goals and not robot.default_goals, 'a dry run sent a goal'
        seen = [list(m.position) for m in robot.joint_msgs[before:]]
        assert seen and all(q == PARKED for q in seen), 'the joints moved in a dry run'
        # dry_run may be switched off at run time; a driver stopped mid-push cancels the goal
        set_parameter(robot, 'dry_run', False)
        robot.mode = 'hang'
        robot.send(*GOOD)
        assert wait_for(lambda: robot.executing, 10.0), 'no goal once dry_run was false'
        assert wait_for(lambda: 'sending' in s.log.read_text(), 5.0)
        time.sleep(1.0)                             # the goal's acceptance reaches the driver
        stop(s.proc)
        assert wait_for(lambda: robot.cancels, 5.0), 'the stopped driver left its goal running'
    finally:
        print(s.close()[-3000:])


def set_parameter(node, name: str, value: bool) -> None:
    client = node.create_client(SetParameters, '/push_ur_driver/set_parameters')
    try:
        assert client.wait_for_service(timeout_sec=10.0)
        future = client.call_async(SetParameters.Request(parameters=[Parameter(
            name=name, value=ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=value))]))
        assert wait_for(future.done, 10.0)
        assert future.result().results[0].successful, future.result().results[0].reason
    finally:
        node.destroy_client(client)
