"""The interfaces of Universal Robots' ROS 2 driver (ur_robot_driver), played by the sim (`interface:=ur`).

On the sim node: FollowJointTrajectory action servers on the three trajectory controllers'
names, `/io_and_status_controller/robot_program_running` (std_msgs/Bool, latched, on change) and
`/speed_scaling_state_broadcaster/speed_scaling` (std_msgs/Float64, percent, SPEED_SCALING_RATE),
plus fault services for tests and evaluation: `/sim/stop_program`, `/sim/start_program`,
`/sim/protective_stop` (std_srvs/Trigger) and `/sim/set_speed_scaling` (push_msgs/SetSpeedScaling).
The node publishes `/joint_states` itself. Trajectories are followed by `trajectory_follower.py`.

- Goals are rejected while the robot program is not running (as ur_robot_driver does); an accepted
  goal that is malformed ends aborted with INVALID_JOINTS, INVALID_GOAL or OLD_HEADER_TIMESTAMP and
  the reason, leaving a running goal alone.
- One goal moves at a time: a new valid goal aborts the running one (INVALID_GOAL, 'preempted by
  a newer goal') and starts from where the arm is; a cancel holds the arm and ends the goal
  canceled.
- A program stop, a protective stop or a /sim/reset aborts the running goal with
  PATH_TOLERANCE_VIOLATED (the arm no longer follows the path) and the reason; the arm holds. A
  protective stop also makes the speed scaling 0 and the program not running, until
  /sim/start_program (on a UR the program pauses and must be resumed).
- Only scaled_joint_trajectory_controller and passthrough_trajectory_controller follow the speed
  scaling; under joint_trajectory_controller the robot slows all the same and the goal ends
  PATH_TOLERANCE_VIOLATED (trajectory_follower.py).
"""
import math
import threading
import time

from control_msgs.action import FollowJointTrajectory
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup, ReentrantCallbackGroup
from rclpy.duration import Duration
from std_msgs.msg import Bool, Float64
from std_srvs.srv import Trigger

from push_msgs.srv import SetSpeedScaling
from push_perception.qos import LATCHED
from push_perception.ros_io import stamp_ns
from push_sim import trajectory_follower as tf
from push_sim.arm import JOINT_NAMES

CONTROLLERS = {'scaled_joint_trajectory_controller': True,     # name: follows the speed scaling
               'joint_trajectory_controller': False,
               'passthrough_trajectory_controller': True}
PROGRAM_RUNNING_TOPIC = '/io_and_status_controller/robot_program_running'
SPEED_SCALING_TOPIC = '/speed_scaling_state_broadcaster/speed_scaling'
SPEED_SCALING_RATE = 20.0     # Hz
FEEDBACK_RATE = 20.0          # Hz of wall time, while a goal runs
PREEMPTED = tf.Outcome(tf.INVALID_GOAL, 'preempted by a newer goal')
CANCELED = tf.Outcome(tf.SUCCESSFUL, 'canceled')


def _seconds(duration) -> float:
    return duration.sec + duration.nanosec * 1e-9


class _Motion:
    """The goal that moves the arm; other threads set `stop` to end it."""

    def __init__(self):
        self.stop: tf.Outcome | None = None


class URDriverInterface:
    """ur_robot_driver's controller and status interfaces on `node`, over `world` (arm mode).

    lock: the node's world lock (held for every physics step). episode(): a number that changes
    with every world reset (a goal running across one is aborted). on_motion_end(): called under
    the lock after a goal moved the arm and it holds (the node lets the object settle and
    publishes a fresh mask).
    """

    def __init__(self, node, world, lock, *, tf_prefix: str = '', real_time: bool = False,
                 episode=lambda: 0, on_motion_end=lambda: None):
        self._node, self._world, self._lock = node, world, lock
        self._names = tuple(tf_prefix + n for n in JOINT_NAMES)
        self._real_time = real_time
        self._episode, self._on_motion_end = episode, on_motion_end
        self._program_running = True
        self._protective_stop = False
        self._slider = 100.0                   # percent, set by /sim/set_speed_scaling
        self._slot = threading.Condition()     # guards _motion and _newest
        self._motion: _Motion | None = None
        self._newest = 0

        self._program_pub = node.create_publisher(Bool, PROGRAM_RUNNING_TOPIC, LATCHED)
        self._scaling_pub = node.create_publisher(Float64, SPEED_SCALING_TOPIC, 10)
        actions = ReentrantCallbackGroup()
        self._servers = [
            ActionServer(node, FollowJointTrajectory, f'/{name}/follow_joint_trajectory',
                         execute_callback=self._executor_for(name, scaled),
                         goal_callback=self._on_goal, cancel_callback=self._on_cancel,
                         callback_group=actions)
            for name, scaled in CONTROLLERS.items()]
        faults = MutuallyExclusiveCallbackGroup()
        node.create_service(Trigger, '/sim/stop_program', self._on_stop_program,
                            callback_group=faults)
        node.create_service(Trigger, '/sim/start_program', self._on_start_program,
                            callback_group=faults)
        node.create_service(Trigger, '/sim/protective_stop', self._on_protective_stop,
                            callback_group=faults)
        node.create_service(SetSpeedScaling, '/sim/set_speed_scaling', self._on_set_speed_scaling,
                            callback_group=faults)
        node.create_timer(1.0 / SPEED_SCALING_RATE, self._publish_scaling, callback_group=faults)
        self._publish_program()

    # ---- state ---------------------------------------------------------------------------
    def scaling(self) -> float:
        """The speed scaling now (percent): 0 in a protective stop, else the slider's."""
        return 0.0 if self._protective_stop else self._slider

    def _publish_program(self) -> None:
        self._program_pub.publish(Bool(data=self._program_running))

    def _publish_scaling(self) -> None:
        self._scaling_pub.publish(Float64(data=self.scaling()))

    def stop_motion(self, outcome: tf.Outcome, timeout: float = 10.0) -> None:
        """End the goal moving the arm (if any) with `outcome` and wait until it has ended."""
        end = time.monotonic() + timeout
        with self._slot:
            while self._motion is not None and time.monotonic() < end:
                self._motion.stop = self._motion.stop or outcome
                self._slot.wait(timeout=0.1)

    def _interrupt_motion(self, outcome: tf.Outcome) -> None:
        with self._slot:
            if self._motion is not None and self._motion.stop is None:
                self._motion.stop = outcome

    # ---- goals ---------------------------------------------------------------------------
    def _on_goal(self, goal) -> GoalResponse:
        if not self._program_running:
            self._node.get_logger().warn(
                'FollowJointTrajectory goal rejected: the robot program is not running'
                + (' (protective stop)' if self._protective_stop else ''))
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def _on_cancel(self, _goal_handle) -> CancelResponse:
        return CancelResponse.ACCEPT

    def _executor_for(self, controller: str, scaled: bool):
        return lambda goal_handle: self._execute(controller, scaled, goal_handle)

    def _prepare(self, goal):
        """(trajectory, tolerances, start delay) of a goal; TrajectoryError if it is refused."""
        if goal.multi_dof_trajectory.joint_names:
            raise tf.TrajectoryError(tf.INVALID_JOINTS, 'multi-DOF trajectories are not supported')
        traj = goal.trajectory
        points = [(_seconds(p.time_from_start), list(p.positions), list(p.velocities))
                  for p in traj.points]
        trajectory = tf.parse_trajectory(traj.joint_names, points, self._names)
        tolerances = tf.Tolerances.from_goal(
            self._names, {t.name: t.position for t in goal.path_tolerance},
            {t.name: t.position for t in goal.goal_tolerance}, _seconds(goal.goal_time_tolerance))
        stamp = stamp_ns(traj.header.stamp)
        delay = tf.start_delay(stamp, self._node.get_clock().now().nanoseconds)
        with self._lock:
            _, q, _ = self._world.joint_state()
        arm = self._world.arm
        tf.check_start(trajectory, q, arm.lower, arm.upper)
        return trajectory, tolerances, delay

    def _take_over(self, motion: _Motion) -> bool:
        """Make `motion` the one that moves, preempting the running one; False if a newer goal
        came meanwhile (this one is preempted before it starts)."""
        with self._slot:
            self._newest += 1
            ticket = self._newest
            while self._motion is not None and self._newest == ticket:
                self._motion.stop = self._motion.stop or PREEMPTED
                self._slot.wait(timeout=0.1)
            if self._newest != ticket:
                return False
            self._motion = motion
            return True

    def _release(self, motion: _Motion) -> None:
        with self._slot:
            if self._motion is motion:
                self._motion = None
            self._slot.notify_all()

    def _execute(self, controller: str, scaled: bool, goal_handle):
        t0 = (time.monotonic(), time.thread_time())
        try:
            trajectory, tolerances, delay = self._prepare(goal_handle.request)
        except tf.TrajectoryError as e:
            return self._finish(goal_handle, controller, tf.Outcome(e.code, str(e)), t0)
        except Exception as e:      # a malformed goal must not take the driver down
            return self._finish(goal_handle, controller,
                                tf.Outcome(tf.INVALID_GOAL, f'{type(e).__name__}: {e}'), t0)
        motion = _Motion()
        if not self._take_over(motion):
            return self._finish(goal_handle, controller, PREEMPTED, t0)
        follower = None
        try:
            if not self._program_running:
                outcome = tf.Outcome(tf.PATH_TOLERANCE_VIOLATED, 'the robot program is not running')
            else:
                episode = self._episode()
                with self._lock:
                    follower = tf.TrajectoryFollower(self._world, trajectory, tolerances,
                                                     scaled=scaled, delay=delay)
                outcome = follower.run(
                    scaling=self.scaling,
                    interrupt=lambda: self._interruption(motion, goal_handle, episode),
                    real_time=self._real_time, lock=self._lock,
                    on_progress=lambda f: self._feedback(goal_handle, f),
                    progress_period=1.0 / FEEDBACK_RATE)
                with self._lock:
                    if self._episode() == episode:
                        self._on_motion_end()
        except Exception as e:      # a failure in the physics ends the goal, not the driver
            outcome = tf.Outcome(tf.PATH_TOLERANCE_VIOLATED, f'{type(e).__name__}: {e}')
            self._node.get_logger().error(f'{controller}: {outcome.reason}')
        finally:
            self._release(motion)
        return self._finish(goal_handle, controller, outcome, t0, follower, trajectory.duration)

    def _interruption(self, motion: _Motion, goal_handle, episode) -> tf.Outcome | None:
        if goal_handle.is_cancel_requested:
            return CANCELED
        if motion.stop is not None:
            return motion.stop
        if self._episode() != episode:
            return tf.Outcome(tf.PATH_TOLERANCE_VIOLATED, 'the world was reset (/sim/reset)')
        return None

    def _feedback(self, goal_handle, follower: tf.TrajectoryFollower) -> None:
        msg = FollowJointTrajectory.Feedback()
        msg.header.stamp = self._node.get_clock().now().to_msg()
        msg.joint_names = list(self._names)
        at = Duration(seconds=max(follower.time, 0.0)).to_msg()
        for point, (q, qdot) in ((msg.desired, follower.desired), (msg.actual, follower.actual),
                                 (msg.error, follower.error)):
            point.positions, point.velocities = q.tolist(), qdot.tolist()
            point.time_from_start = at
        goal_handle.publish_feedback(msg)

    def _finish(self, goal_handle, controller: str, outcome: tf.Outcome, t0: tuple,
                follower=None, duration: float = 0.0):
        if outcome is CANCELED:
            goal_handle.canceled()
        elif outcome.ok:
            goal_handle.succeed()
        else:
            goal_handle.abort()
        verdict = ('canceled' if outcome is CANCELED else 'succeeded' if outcome.ok
                   else f'aborted ({outcome.code}: {outcome.reason})')
        moved = (f' after {follower.steps * tf.TIME_STEP:.2f} s of sim time' if follower else '')
        self._node.get_logger().info(
            f'{controller}: trajectory of {duration:.2f} s {verdict} in '
            f'{time.monotonic() - t0[0]:.2f} s ({time.thread_time() - t0[1]:.2f} s CPU){moved}')
        return FollowJointTrajectory.Result(error_code=outcome.code,
                                            error_string=outcome.reason)

    # ---- fault services -----------------------------------------------------------------
    def _set_program(self, running: bool) -> bool:
        changed = running != self._program_running
        self._program_running = running
        if changed:
            self._publish_program()
        return changed

    def _on_stop_program(self, _request, response):
        self._set_program(False)
        self._interrupt_motion(tf.Outcome(tf.PATH_TOLERANCE_VIOLATED,
                                          'the robot program stopped (/sim/stop_program)'))
        response.success, response.message = True, 'robot program stopped'
        self._node.get_logger().info('robot program stopped')
        return response

    def _on_start_program(self, _request, response):
        was_protective = self._protective_stop
        self._protective_stop = False
        changed = self._set_program(True)
        response.success = True
        response.message = ('robot program running' + (' (protective stop cleared)'
                                                        if was_protective else '')
                            if changed else 'the robot program was already running')
        self._node.get_logger().info(response.message)
        return response

    def _on_protective_stop(self, _request, response):
        self._protective_stop = True
        self._set_program(False)
        self._interrupt_motion(tf.Outcome(tf.PATH_TOLERANCE_VIOLATED,
                                          'protective stop (/sim/protective_stop)'))
        self._publish_scaling()
        response.success = True
        response.message = 'protective stop: speed scaling 0, program paused until /sim/start_program'
        self._node.get_logger().warn(response.message)
        return response

    def _on_set_speed_scaling(self, request, response):
        percent = request.percent
        if not (math.isfinite(percent) and 0.0 <= percent <= 100.0):
            response.success = False
            response.message = f'speed scaling {percent} % outside [0, 100] %'
            return response
        self._slider = float(percent)
        self._publish_scaling()
        response.success, response.message = True, f'speed scaling {percent:g} %'
        return response
