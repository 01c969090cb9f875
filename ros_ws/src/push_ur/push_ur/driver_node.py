"""The `driver` node of push_ur: the push driver contract (docs/INTERFACES.md) on a real UR arm
under Universal Robots' ROS 2 driver (`ur_robot_driver`), or the sim in `interface:=ur`.

Commands wait in a bounded queue (`queue_depth`) and run in order on one worker thread
(`push_perception.command_queue`, as in the sim). Each gets exactly one /push/result. At start the worker compiles the kinematics (numba, seconds)
and only then publishes /push/result and subscribes to /push/command: a planner waits for a
/push/result publisher (a driver that takes commands) before it sends a command. Before anything moves a command is REJECTED when
`command_gate` refuses it (on arrival and again just before it runs; the driver's start counts as a reset), when
its segment is malformed (NaN, zero length, an end outside PUSH_WORKSPACE, a speed outside
[min_push_speed, max_push_speed]), when the robot program is not running (or nothing was heard on
robot_program_running yet), when no /joint_states came yet, when its start lies on the object in
the latest mask or within the pusher radius + 1 mm of it, when `plan_push` cannot plan it from the
current joints, in a dry run, when no action server answers within `server_timeout`, or when the
controller rejects the goal. Once the controller accepted the trajectory a break-off is FAILED:
a result other than SUCCESSFUL (its error code's name and error_string), the robot program
stopping, speed scaling at 0 longer than `speed_scaling_timeout`, or no answer within the
trajectory's duration (at the speed scaling seen) + `result_margin`; the last three cancel the
goal. After SUCCESSFUL the result is EXECUTED with `mask_stamp` = the stamp of the first /push/mask
stamped at least `settle_time` after the controller answered, or zero when none comes within
`mask_timeout` (the planner and the PPE then take the first mask after the result).

The worker waits on threading.Events that the action client's futures set from the executor's
threads (a MultiThreadedExecutor), so no callback ever blocks on another. `/push_ur/reset` waits
for the push in flight, goes before the next queued command, forwards the request to
`reset_service` if one is set and marks the world reset when it succeeded.
"""
import math
import threading
import time

import numpy as np
import rclpy
from action_msgs.msg import GoalStatus
from control_msgs.action import FollowJointTrajectory
from geometry_msgs.msg import PoseStamped
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup, ReentrantCallbackGroup
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Bool, Float64
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import MarkerArray

from push_msgs.msg import PushCommand, PushResult
from push_msgs.srv import ResetEpisode
from push_perception.command_queue import CommandQueue, result_for
from push_perception.contract import PLANE_HEIGHT, PUSHER_RADIUS
from push_perception.geometry import mask_state
from push_perception.params import declare
from push_perception.qos import LATCHED, RELIABLE, SENSOR_DATA
from push_perception.ros_io import CameraTracker, image_to_mask, stamp_ns
from push_perception.threaded_node import ThreadedNode
from push_ur.action_client import LockedActionClient
from push_ur.command_checks import ExecutionWatch, SpeedRange, check_segment, check_start_clear
from push_ur.joint_reader import JointReader
from push_ur.kinematics import warm
from push_ur.push_motion import MotionError, MotionLimits, plan_push, pusher_kinematics
from push_ur.trajectory_msg import error_code_name, joint_trajectory, tip_path_markers

PROGRAM_TOPIC = '/io_and_status_controller/robot_program_running'
SCALING_TOPIC = '/speed_scaling_state_broadcaster/speed_scaling'
ANY_PUBLISHER = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)  # matches either
CANCEL_WAIT = 3.0         # s to wait for a cancelled goal's answers
RESET_TIMEOUT = 60.0      # s to wait for reset_service's answer
READY_TIMEOUT = 120.0     # s a reset waits for the kinematics to compile
STATUS_NAMES = {GoalStatus.STATUS_ABORTED: 'aborted', GoalStatus.STATUS_CANCELED: 'canceled',
                GoalStatus.STATUS_SUCCEEDED: 'succeeded', GoalStatus.STATUS_UNKNOWN: 'unknown'}

DYNAMIC = ('dry_run',)     # parameters that may change at run time; the others are read-only
PARAMETERS = {
    'controller': ('scaled_joint_trajectory_controller',
                   'ur_robot_driver controller whose /<controller>/follow_joint_trajectory takes the '
                   'pushes: scaled_joint_trajectory_controller, joint_trajectory_controller or '
                   'passthrough_trajectory_controller'),
    'tf_prefix': ('', "prefix of the joint names (the UR launch file's tf_prefix)"),
    'ur_type': ('ur10', 'arm model for the kinematics: ur10 or ur10e (also ur3, ur5, ur3e, ur5e, ur20)'),
    'base_xyz': ([-0.70, 0.0, 0.0], "position of the controller's `base` frame in table (m)"),
    'base_rpy': ([0.0, 0.0, math.pi], "roll, pitch, yaw of `base` in table (rad); `base` is "
                                      'base_link turned by pi about z'),
    'calibration': ('', 'table calibration YAML; its robot_base {position, orientation} replaces '
                        'base_xyz/base_rpy; empty = use them'),
    'tool_length': (0.20, 'tool0 to the pusher tip along tool0 z (m)'),
    'pusher_radius': (PUSHER_RADIUS, 'pusher radius (m): a start needs this + 1 mm from the object'),
    'parked_joints': ([0.0, -2.3, 1.4, -0.671, -1.5708, 0.0],
                      'joints (rad) the arm returns to after each push, out of the camera view'),
    'joint_speed': (1.0, 'joint speed of the joint-space moves to and from the push (rad/s)'),
    'push_speed': (0.05, "pusher speed along the segment for a command's speed 0 (m/s)"),
    'min_push_speed': (0.005, 'slowest commanded speed taken (m/s)'),
    'max_push_speed': (0.2, 'fastest commanded speed taken (m/s)'),
    'object_height': (0.10, 'object height (m) the tip clears when above it, until '
                            '/push/object_height (std_msgs/Float64) gives one'),
    'queue_depth': (8, 'commands that may wait for execution; more are refused'),
    'max_command_age': (10.0, 'commands stamped longer ago are refused (s); 0 = no limit'),
    'speed_scaling_timeout': (10.0, 'a push held at speed scaling 0 longer than this is cancelled (s)'),
    'server_timeout': (5.0, 'wait this long for the action server and its goal response (s)'),
    'result_margin': (5.0, "the controller's result may come this long after the trajectory's "
                           'duration (s); later: cancelled, FAILED'),
    'settle_time': (0.2, "mask_stamp is the first mask stamped this long after the controller's "
                         'answer (s)'),
    'mask_timeout': (5.0, 'wait this long for that mask; none: EXECUTED with mask_stamp 0 (s)'),
    'dry_run': (False, 'plan and publish the trajectory, answer REJECTED "dry run", move nothing '
                       '(may be set at run time: ros2 param set /push_ur_driver dry_run true)'),
    'plane_height': (PLANE_HEIGHT, 'height (m) at which mask pixels meet the table, as perception has it'),
    'reset_service': ('', 'ResetEpisode service /push_ur/reset forwards to (the sim: /sim/reset); '
                          'empty = none, the operator places the object'),
}


def base_pose(xyz, rpy) -> np.ndarray:
    """4x4 pose of a frame at xyz turned by roll, pitch, yaw (about x, then y, then z of the parent)."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    T = np.eye(4)
    T[:3, :3] = [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                 [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                 [-sp, cp * sr, cp * cr]]
    T[:3, 3] = [float(v) for v in xyz]
    return T


class UrDriver(ThreadedNode):
    """Push driver for a UR arm behind ur_robot_driver's FollowJointTrajectory controllers."""

    def __init__(self):
        super().__init__('push_ur_driver')
        p = self._params = {name: declare(self, name, default, text, read_only=name not in DYNAMIC)
                            for name, (default, text) in PARAMETERS.items()}
        self._speeds = SpeedRange(p['push_speed'], p['min_push_speed'], p['max_push_speed'])
        if self._speeds.problem():
            self.get_logger().error(f'{self._speeds.problem()}: using the defaults')
            self._speeds = SpeedRange()
        self._base = self._base_in_table(p)
        self._kin = pusher_kinematics(p['ur_type'], p['tool_length'])
        self._limits = MotionLimits(parked=tuple(float(v) for v in p['parked_joints']),
                                    free_velocity=(float(p['joint_speed']),) * 6)
        self._action_name = f"/{p['controller']}/follow_joint_trajectory"

        self._state_lock = threading.Lock()      # the readings below
        self._program_running = None             # None: nothing heard yet
        self._scaling = 1.0                      # fraction; 1 until the broadcaster says otherwise
        self._object_height = float(p['object_height'])
        self._mask_msg = None
        self._mask_cond = threading.Condition(self._state_lock)
        self._watch = None                       # ExecutionWatch of the goal in flight
        self._in_flight = None                   # its goal handle
        self._cameras = CameraTracker(p['plane_height'])

        self._commands = CommandQueue(self, p['queue_depth'], p['max_command_age'], self._execute,
                                      lambda result: self._result_pub.publish(result),
                                      check=self._segment_problem,
                                      speed_of=lambda msg: msg.speed or self._speeds.default)

        # Mutually exclusive groups keep each topic's messages in their order (a reentrant group
        # could run two commands' callbacks at once and queue them swapped); the action and
        # service clients' callbacks run beside them, while the worker or a reset waits.
        commands = MutuallyExclusiveCallbackGroup()
        readings = MutuallyExclusiveCallbackGroup()
        clients = ReentrantCallbackGroup()
        services = MutuallyExclusiveCallbackGroup()
        self._trajectory_pub = self.create_publisher(JointTrajectory, '/push_ur/planned_trajectory',
                                                     RELIABLE)
        self._markers_pub = self.create_publisher(MarkerArray, '/push_ur/tip_path', RELIABLE)
        self._commands_group = commands      # /push/command and /push/result come once the kinematics are compiled
        self.create_subscription(Bool, PROGRAM_TOPIC, self._on_program, LATCHED,
                                 callback_group=readings)
        self.create_subscription(Float64, SCALING_TOPIC, self._on_scaling, ANY_PUBLISHER,
                                 callback_group=readings)
        self._joints = JointReader(self.context, p['tf_prefix'], self._on_bad_joints)
        self.create_subscription(Float64, '/push/object_height', self._on_object_height,
                                 ANY_PUBLISHER, callback_group=readings)
        self.create_subscription(Image, '/push/mask', self._on_mask, SENSOR_DATA,
                                 callback_group=readings)
        self.create_subscription(CameraInfo, '/push/camera_info', self._on_info, SENSOR_DATA,
                                 callback_group=readings)
        self.create_subscription(PoseStamped, '/push/camera_pose', self._on_camera_pose, LATCHED,
                                 callback_group=readings)
        self._client = LockedActionClient(self, FollowJointTrajectory, self._action_name,
                                          callback_group=clients)
        self._reset_client = (self.create_client(ResetEpisode, p['reset_service'],
                                                 callback_group=clients)
                              if p['reset_service'] else None)
        self.create_service(ResetEpisode, '/push_ur/reset', self._on_reset, callback_group=services)

        self._ready = threading.Event()          # set once the kinematics are compiled
        self._worker = threading.Thread(target=self._work, daemon=True)
        self._worker.start()
        x, y, z = self._base[:3, 3]
        self.get_logger().info(
            f"push_ur driver ready: {p['ur_type']} on {self._action_name}, tf_prefix "
            f"'{p['tf_prefix']}', base at ({x:.3f}, {y:.3f}, {z:.3f}) in table, push speed "
            f'{self._speeds.default} m/s in [{self._speeds.low}, {self._speeds.high}]'
            + (', DRY RUN' if p['dry_run'] else ''))

    def _base_in_table(self, p) -> np.ndarray:
        """The controller's `base` in table: from the calibration file's robot_base if given."""
        if p['calibration']:
            from push_perception.calibration_file import load_calibration, pose_matrix
            try:
                base = load_calibration(p['calibration']).get('robot_base')
            except ValueError as err:
                self.get_logger().error(f'{err}: using base_xyz/base_rpy')
            else:
                if base is not None:
                    return pose_matrix(base['position'], base['orientation'])
                self.get_logger().error(f"{p['calibration']} has no robot_base: using "
                                        'base_xyz/base_rpy')
        xyz, rpy = list(p['base_xyz']), list(p['base_rpy'])
        if len(xyz) != 3 or len(rpy) != 3 or not np.all(np.isfinite(xyz + rpy)):
            self.get_logger().error(f'base_xyz {xyz} / base_rpy {rpy} must be 3 finite numbers '
                                    'each: using the defaults')
            xyz, rpy = PARAMETERS['base_xyz'][0], PARAMETERS['base_rpy'][0]
        return base_pose(xyz, rpy)

    # ---- readings ---------------------------------------------------------------------------
    def _on_program(self, msg: Bool) -> None:
        with self._state_lock:
            self._program_running = bool(msg.data)
            if not msg.data and self._watch is not None:
                self._watch.program_stopped(f'the robot program stopped during the push '
                                            f'({PROGRAM_TOPIC} false)')

    def _on_scaling(self, msg: Float64) -> None:
        if not math.isfinite(msg.data):
            self.get_logger().warning(f'speed scaling {msg.data} ignored', throttle_duration_sec=5.0)
            return
        fraction = min(max(msg.data / 100.0, 0.0), 1.0)     # the broadcaster sends percent
        with self._state_lock:
            self._scaling = fraction
            if self._watch is not None:
                self._watch.scaling(fraction, time.monotonic())

    def _on_bad_joints(self, names: list) -> None:
        self.get_logger().warning(
            f"/joint_states without the 6 finite joints '{self._params['tf_prefix']}"
            f"shoulder_pan_joint'...: names {names}", throttle_duration_sec=5.0)

    def _on_object_height(self, msg: Float64) -> None:
        if not (math.isfinite(msg.data) and 0.0 <= msg.data <= 0.5):
            self.get_logger().warning(f'object height {msg.data} m ignored (not in [0, 0.5] m)',
                                      throttle_duration_sec=5.0)
            return
        with self._state_lock:
            self._object_height = float(msg.data)

    def _on_mask(self, msg: Image) -> None:
        with self._mask_cond:
            self._mask_msg = msg
            self._mask_cond.notify_all()

    def _on_info(self, msg: CameraInfo) -> None:
        with self._state_lock:
            problem = self._cameras.update_info(msg)
        if problem:
            self.get_logger().warning(problem, throttle_duration_sec=5.0)

    def _on_camera_pose(self, msg: PoseStamped) -> None:
        with self._state_lock:
            problem = self._cameras.update_pose(msg)
        if problem:
            self.get_logger().warning(problem, throttle_duration_sec=5.0)

    # ---- commands ---------------------------------------------------------------------------
    def _segment_problem(self, msg: PushCommand) -> str:
        return check_segment((msg.start.x, msg.start.y), (msg.end.x, msg.end.y), msg.speed, self._speeds)[0]

    def _work(self) -> None:
        t0 = time.monotonic()
        try:
            warm()                   # numba compiles the IK kernels: seconds, once per process
        except Exception as err:     # then each command's planning reports it
            self.get_logger().error(f'compiling the kinematics failed: {type(err).__name__}: {err}')
        self._result_pub = self.create_publisher(PushResult, '/push/result', RELIABLE)
        self._ready.set()
        self.create_subscription(PushCommand, '/push/command', self._commands.on_command, RELIABLE,
                                 callback_group=self._commands_group)
        self.get_logger().info(f'kinematics compiled in {time.monotonic() - t0:.1f} s: taking commands')
        self._commands.run()

    def _execute(self, msg: PushCommand) -> PushResult:
        """Check, plan and run one command (worker thread, under the command queue's lock)."""
        start, end = (msg.start.x, msg.start.y), (msg.end.x, msg.end.y)
        _, speed = check_segment(start, end, msg.speed, self._speeds)
        with self._state_lock:
            running, height = self._program_running, self._object_height
        q0 = self._joints.latest()
        reason = (self._not_ready(running, q0) or self._object_problem(start))
        if reason:
            return result_for(msg, PushResult.REJECTED, reason)
        try:
            motion = plan_push(self._kin, q0, start, end, speed, height, self._base, self._limits)
        except MotionError as err:
            return result_for(msg, PushResult.REJECTED, f'cannot plan the push: {err.reason}')
        except Exception as err:     # a planner bug: still nothing moved
            return result_for(msg, PushResult.REJECTED,
                                f'cannot plan the push: {type(err).__name__}: {err}')
        trajectory = joint_trajectory(motion, self._params['tf_prefix'])
        self._trajectory_pub.publish(trajectory)
        self._markers_pub.publish(tip_path_markers(motion, self.get_clock().now().to_msg()))
        plan = f'{len(motion.times)} points over {motion.duration:.2f} s at {speed:.3f} m/s'
        if self.get_parameter('dry_run').value:
            return result_for(msg, PushResult.REJECTED,
                                f'dry run: planned {plan} on /push_ur/planned_trajectory; '
                                'nothing moved')
        self.get_logger().info(f'push {msg.id}: sending {plan} to {self._action_name}')
        return self._follow(msg, trajectory, motion.duration)

    def _not_ready(self, running, q0) -> str:
        if running is None:
            return f'robot program state unknown: nothing heard on {PROGRAM_TOPIC} yet'
        if not running:
            return (f'robot program not running ({PROGRAM_TOPIC} false): start External Control '
                    'on the pendant')
        if q0 is None:
            return (f"no /joint_states with the joints '{self._params['tf_prefix']}"
                    "shoulder_pan_joint'... heard yet")
        return ''

    def _object_problem(self, start) -> str:
        """Why the pusher may not come down at `start` given the latest mask ('' if it may)."""
        with self._state_lock:
            camera, mask_msg, missing = self._cameras.model, self._mask_msg, self._cameras.missing()
        why = 'cannot check the start against the object: '
        if camera is None:
            return why + f'no camera model yet (waiting for {missing})'
        if mask_msg is None:
            return why + 'no /push/mask yet'
        try:
            state = mask_state(image_to_mask(mask_msg), camera)
        except ValueError as err:
            return why + str(err)
        if not state.valid:
            return '' if state.blob_count == 0 else why + state.reason
        return check_start_clear(start, state.contour, self._params['pusher_radius'])

    # ---- execution --------------------------------------------------------------------------
    def _follow(self, msg: PushCommand, trajectory: JointTrajectory, duration: float) -> PushResult:
        """Send the trajectory and wait for the controller's answer, cancelling on a fault."""
        timeout = self._params['server_timeout']
        if not self._client.wait_for_server(timeout_sec=timeout):
            return result_for(msg, PushResult.REJECTED,
                                f'no action server {self._action_name} within {timeout:.1f} s '
                                f"(is {self._params['controller']} active?)")
        goal = FollowJointTrajectory.Goal(trajectory=trajectory)
        sent = self._client.send_goal_async(goal)
        if not _wait(sent, timeout):
            sent.add_done_callback(_cancel_late)
            return result_for(msg, PushResult.FAILED,
                                f'controller did not answer the goal request within {timeout:.1f} s')
        handle = sent.result()
        if not handle.accepted:
            return result_for(msg, PushResult.REJECTED,
                                f'{self._action_name} rejected the goal (nothing moved)')
        answer = handle.get_result_async()
        answered = _done_event(answer)
        with self._state_lock:
            self._in_flight = handle
            watch = self._watch = ExecutionWatch(
                time.monotonic(), duration, self._params['result_margin'],
                self._params['speed_scaling_timeout'], self._scaling)
            if self._program_running is False:
                watch.program_stopped(f'the robot program stopped during the push ({PROGRAM_TOPIC} false)')
        try:
            while not (answered.wait(0.05) or answer.done()):
                with self._state_lock:
                    reason = watch.check(time.monotonic())
                if reason:
                    self._cancel(handle, answer)
                    return result_for(msg, PushResult.FAILED, f'cancelled: {reason}')
        finally:
            with self._state_lock:
                self._watch = self._in_flight = None
        ended_ns = self.get_clock().now().nanoseconds
        response = answer.result()
        code, text = response.result.error_code, response.result.error_string
        if response.status != GoalStatus.STATUS_SUCCEEDED or code != FollowJointTrajectory.Result.SUCCESSFUL:
            status = STATUS_NAMES.get(response.status, f'status {response.status}')
            return result_for(msg, PushResult.FAILED,
                                f'controller {status} the trajectory: {error_code_name(code)} '
                                f'({code})' + (f': {text}' if text else ''))
        result = result_for(msg, PushResult.EXECUTED)
        result.mask_stamp = self._mask_after(ended_ns + int(self._params['settle_time'] * 1e9), msg.id)
        return result

    def _cancel(self, handle, answer) -> None:
        """Cancel the goal and wait a little for the controller to confirm and answer."""
        cancel = handle.cancel_goal_async()
        if not _wait(cancel, CANCEL_WAIT):
            self.get_logger().warning(f'{self._action_name} did not confirm the cancel within '
                                      f'{CANCEL_WAIT:.0f} s')
        _wait(answer, CANCEL_WAIT)

    def _mask_after(self, after_ns: int, cmd_id: int):
        """The stamp of the first mask stamped at or after `after_ns`; zero after mask_timeout."""
        deadline = time.monotonic() + self._params['mask_timeout']
        with self._mask_cond:
            while True:
                m = self._mask_msg
                if m is not None and stamp_ns(m.header.stamp) >= after_ns:
                    return m.header.stamp
                left = deadline - time.monotonic()
                if left <= 0:
                    break
                self._mask_cond.wait(left)
        self.get_logger().warning(f"push {cmd_id}: no /push/mask within mask_timeout "
                                  f"{self._params['mask_timeout']:.1f} s after the motion: "
                                  'mask_stamp 0 (the first mask after the result counts)')
        return PushResult().mask_stamp

    # ---- reset ------------------------------------------------------------------------------
    def _on_reset(self, request, response):
        """Wait for the kinematics and the push in flight, forward the request, mark the world
        reset (a caller that resets before its first command finds the driver taking commands)."""
        self._ready.wait(READY_TIMEOUT)
        with self._commands.exclusive():
            if self._reset_client is not None:
                response = self._forward_reset(request, response)
                if not response.success:
                    self.get_logger().warning(f'reset refused by {self._params["reset_service"]}: '
                                              f'{response.message}')
                    return response
            else:
                response.success = True
                response.message = ('world marked reset: commands stamped before now are refused '
                                    '(place the object by hand)')
            self._commands.mark_reset()
        by = f" by {self._params['reset_service']}" if self._reset_client else ' (no reset_service)'
        self.get_logger().info(f'reset: world marked reset{by}: commands stamped before it are refused')
        return response

    def _forward_reset(self, request, response):
        name, timeout = self._params['reset_service'], self._params['server_timeout']
        if not self._reset_client.wait_for_service(timeout_sec=timeout):
            response.success, response.message = False, f'no service {name} within {timeout:.1f} s'
            return response
        future = self._reset_client.call_async(request)
        if not _wait(future, RESET_TIMEOUT) or future.result() is None:
            response.success, response.message = False, f'{name} did not answer within {RESET_TIMEOUT:.0f} s'
            return response
        return future.result()

    def shutdown(self) -> None:
        """Cancel the trajectory in flight (the arm stops where it is) and stop the worker."""
        self._commands.stop()
        with self._state_lock:
            handle = self._in_flight
        if handle is not None:
            self.get_logger().warning('shutting down during a push: cancelling its trajectory')
            handle.cancel_goal_async()
        self._worker.join(timeout=5.0)
        self._joints.close()


def _done_event(future) -> threading.Event:
    """An Event that the executor sets when the rclpy future is done."""
    done = threading.Event()
    future.add_done_callback(lambda _: done.set())
    return done


def _wait(future, timeout: float) -> bool:
    """Wait (off the executor) until an rclpy future is done; True if it is."""
    return _done_event(future).wait(timeout) or future.done()


def _cancel_late(future) -> None:
    """A goal accepted after the driver gave up on it is cancelled at once."""
    handle = future.result() if future.exception() is None else None
    if handle is not None and handle.accepted:
        handle.cancel_goal_async()


def main(args=None):
    rclpy.init(args=args)
    node = UrDriver()
    executor = MultiThreadedExecutor(num_threads=4)
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        try:                  # a second Ctrl-C (ros2 run forwards one) must not leave a traceback
            node.shutdown()
            node.destroy_node()
        except KeyboardInterrupt:
            pass
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
