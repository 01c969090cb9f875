"""The `sim` node: PushWorld behind the driver contract of docs/INTERFACES.md, plus the /sim/ services.

Commands wait in a bounded queue (`queue_depth`; a full queue refuses the command) and are executed
in order by one worker thread (`push_perception.command_queue`, as in push_ur; the only thread
that steps the physics, under a lock shared with the services); `command_gate` refuses stale ones (before the last reset, older than
`max_command_age`) on arrival and again just before execution. A reset has priority over the next
queued command. Timers republish the last mask, the joint states and the true object pose from a
cache that the world's observer refreshes while it moves. /sim/ground_truth answers with the state
now or, given a push id, with the state right after that push: an evaluator that asks once the
push's result has come cannot be handed the state after a later push that ran meanwhile.

With `interface:=ur` the sim plays Universal Robots' driver instead (ur_driver_interface.py):
no /push/command and no /push/result (a push driver such as push_ur makes them), but
FollowJointTrajectory action servers, the program and speed scaling topics and fault services.
The mask is then rendered afresh at `mask_rate` (of wall time, also while the arm moves, as a
camera would see it) and right after every trajectory once the object has settled.
"""
import math
import threading
import time

import numpy as np
import rclpy
from geometry_msgs.msg import Point, Pose, PoseStamped
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup, ReentrantCallbackGroup
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
from sensor_msgs.msg import CameraInfo, Image, JointState

from push_msgs.msg import PushCommand, PushResult
from push_msgs.srv import GetGroundTruth, ResetEpisode
from push_perception.command_queue import CommandQueue, result_for
from push_perception.contract import OBJECT_WORKSPACE, TABLE_FRAME
from push_perception.params import declare
from push_perception.qos import LATCHED, RELIABLE
from push_perception.ros_io import camera_info_msg, mask_to_image, rgb_to_image, stamp_ns
from push_perception.threaded_node import ThreadedNode
from push_perception.transforms import quaternion_from_yaw
from push_sim import objects
from push_sim import trajectory_follower
from push_sim.rgbd_publisher import RGBD_PARAMETERS, make_rgbd_publisher
from push_sim.ur_driver_interface import URDriverInterface
from push_sim.world import PushWorld

TRUTH_KEPT = 64    # executed pushes whose after-state /sim/ground_truth still answers for
FRAMES_KEPT = 512  # camera frames whose state it answers for (over a minute at 5 Hz: an evaluator
                   # on a loaded machine may ask late)


def pose_msg(x: float, y: float, yaw: float) -> Pose:
    """A planar pose as geometry_msgs/Pose on the table (z = 0)."""
    msg = Pose()
    msg.position.x, msg.position.y = float(x), float(y)
    q = quaternion_from_yaw(yaw)
    msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = q
    return msg


def point_msg(xy) -> Point:
    return Point(x=float(xy[0]), y=float(xy[1]), z=0.0)


def resolve_episode(specs: list, name: str, yaml_text: str, randomize: bool, seed: int,
                    pcom=None):
    """(spec, pcom offset) for a reset request; ValueError with the reason if it is invalid."""
    if yaml_text.strip():
        spec = objects.specs_from_yaml(yaml_text)[0]
    elif name:
        by_name = {s.name: s for s in specs}
        if name not in by_name:
            raise ValueError(f"unknown object '{name}' (known: {', '.join(by_name)})")
        spec = by_name[name]
    else:
        spec = specs[0]
    rng = np.random.default_rng(seed)
    if randomize:
        spec = objects.randomize(spec, rng)
    if pcom is not None:
        spec = objects.spec_from_dict({**spec.to_dict(), 'pcom': [float(v) for v in pcom]})
    offset = spec.pcom_offset()
    return spec, (objects.sample_pcom(spec, rng) if offset is None else offset)


class SimNode(ThreadedNode):
    """Simulated UR10 pushing driver."""

    def __init__(self):
        super().__init__('sim')
        p = self._declare_parameters()
        self._specs = objects.load_objects(p['object_file'] or objects.library_path('novel'))
        self._lock = threading.Lock()          # the world: pushes, renders, resets, services
        self._commands = CommandQueue(self, p['queue_depth'], p['max_command_age'], self._execute,
                                      lambda result: self._result_pub.publish(result), lock=self._lock)
        self._cache_lock = threading.Lock()
        self._truth_after: dict = {}           # push id -> _truth() right after it (under self._lock)
        self._truth_at_frame: dict = {}        # camera frame stamp (ns) -> _truth() when rendered
        self.interface, self._tf_prefix = p['interface'], p['tf_prefix']
        if self.interface not in ('push', 'ur') or (self.interface == 'ur' and p['mode'] != 'arm'):
            raise ValueError(f"interface must be 'push' or 'ur' (ur with mode:=arm), got "
                             f"interface:={self.interface} mode:={p['mode']}")
        ur = self.interface == 'ur'
        self._ur: URDriverInterface | None = None     # made once the world is reset
        self._mask_period, self._last_mask = 1.0 / p['mask_rate'], 0.0
        # ur: trajectory_follower paces the steps (real_time); observe at 100 Hz for 30 Hz joints
        self._world = PushWorld(p['mode'], push_speed=p['push_speed'] or None,
                                real_time=p['real_time'] and not ur, observer=self._observe,
                                observe_period=0.01 if ur else 0.02)
        self._episode_name = ''
        self._mask_msg = self._info_msg = None
        self._joints = self._pose = None
        self._joint_period = 1.0 / p['joint_state_rate']
        self._last_joints = 0.0            # monotonic time of the last /joint_states
        self._scene_period = 1.0 / p['scene_image_rate'] if p['scene_image_rate'] > 0 else None
        self._last_scene = 0.0

        self._rgbd = make_rgbd_publisher(self, self._world, self._lock, p)  # camera:=rgbd, else None
        if self._rgbd is None:          # rgbd: a segmentation node makes these from the camera
            self._mask_pub = self.create_publisher(Image, '/push/mask', RELIABLE)
            self._info_pub = self.create_publisher(CameraInfo, '/push/camera_info', RELIABLE)
            self._camera_pose_pub = self.create_publisher(PoseStamped, '/push/camera_pose', LATCHED)
        self._result_pub = (None if ur else
                            self.create_publisher(PushResult, '/push/result', RELIABLE))
        self._joint_pub = self.create_publisher(JointState, '/joint_states', RELIABLE)
        self._truth_pub = self.create_publisher(PoseStamped, '/sim/object_pose', RELIABLE)
        self._scene_pub = self.create_publisher(Image, '/sim/scene_image', 2)

        services = MutuallyExclusiveCallbackGroup()
        timers = ReentrantCallbackGroup()
        if not ur:
            self.create_subscription(PushCommand, '/push/command', self._commands.on_command, RELIABLE,
                                     callback_group=timers)
        self.create_service(ResetEpisode, '/sim/reset', self._on_reset, callback_group=services)
        self.create_service(GetGroundTruth, '/sim/ground_truth', self._on_ground_truth,
                            callback_group=services)

        spec, offset = resolve_episode(self._specs, p['object'], '', p['randomize'], p['seed'])
        with self._lock:
            self._reset_world(spec, (p['initial_x'], p['initial_y'], p['initial_yaw']), offset)
        self._publish_camera_pose()
        self._ur = (URDriverInterface(self, self._world, self._lock, tf_prefix=self._tf_prefix,
                                      real_time=p['real_time'],
                                      episode=lambda: self._commands.last_reset_ns,
                                      on_motion_end=self._after_motion) if ur else None)
        self.create_timer(self._mask_period, self._render_mask_when_idle if ur or self._rgbd
                          else self._republish_mask, callback_group=timers)
        # ur: 10 % above the rate, so that timer jitter keeps /joint_states at or above it
        self.create_timer(self._joint_period / (1.1 if ur else 1.0), self._publish_joints,
                          callback_group=timers)
        self.create_timer(1.0 / p['object_pose_rate'], self._publish_truth,
                          callback_group=timers)
        self._worker = None if ur else threading.Thread(target=self._commands.run, daemon=True)
        if self._worker is not None:
            self._worker.start()
        self.get_logger().info(
            f"sim ready: interface {self.interface}, mode {p['mode']}, object '{spec.name}', "
            f"{len(self._specs)} objects in the file")

    def _declare_parameters(self) -> dict:
        specs = {
            'object_file': ('', 'object YAML file; empty = the installed objects/novel.yaml'),
            'object': ('', 'object name in object_file; empty = the first'),
            'seed': (0, 'seed for a random PCOM and for randomize'),
            'randomize': (False, 'randomise size and aspect ratio of the initial object'),
            'mode': ('arm', "'arm' (UR10 under joint control) or 'fast' (arm-free pusher)"),
            'real_time': (False, 'pace the simulation to wall time; false = as fast as possible'),
            'push_speed': (0.05, 'default pusher speed along a segment (m/s); '
                                 '0 = the mode default'),
            'initial_x': (0.0, 'initial x of the object frame in table (m)'),
            'initial_y': (0.0, 'initial y of the object frame in table (m)'),
            'initial_yaw': (0.0, 'initial yaw of the object frame (rad)'),
            'mask_rate': (2.0, 'rate at which the last mask is republished (Hz); '
                               'interface ur: rendered afresh at this rate'),
            'joint_state_rate': (30.0, 'rate of /joint_states (Hz)'),
            'object_pose_rate': (10.0, 'rate of /sim/object_pose (Hz)'),
            'scene_image_rate': (2.0, 'rate of the RGB view /sim/scene_image (Hz), rendered only '
                                      'while it has a subscriber; 0 = never'),
            'queue_depth': (8, 'commands that may wait for execution; more are refused'),
            'max_command_age': (10.0, 'commands stamped longer ago are refused (s); 0 = no limit'),
            'interface': ('push', "'push' (the push driver contract: /push/command, /push/result) "
                                  "or 'ur' (ur_robot_driver's FollowJointTrajectory controllers; "
                                  'needs mode arm)'),
            'tf_prefix': ('', 'prefix of the joint names in /joint_states and the trajectories'),
            **RGBD_PARAMETERS,
        }
        return {name: declare(self, name, default, text, read_only=True)
                for name, (default, text) in specs.items()}

    # ---- world access (worker thread or services, always under self._lock) -----------------
    def _observe(self) -> None:
        """Called by the world while it steps: refresh the cached readings (and publish the joints
        when due, so they keep coming during a push even if the executor thread is starved)."""
        names, q, qdot = self._world.joint_state()
        with self._cache_lock:
            self._joints = (names, q, qdot)
            self._pose = self._world.object_pose()
        self._send_joints_if_due()
        self._send_scene_if_due()
        if self._ur is not None:        # frames also while the arm moves, as a camera sees it
            self._render_mask_if_due()

    def _reset_world(self, spec, pose, offset) -> None:
        self._world.reset(spec, pose, offset)
        if self._rgbd is not None:
            self._rgbd.on_reset()
        self._commands.mark_reset()
        self._episode_name = spec.name
        self._observe()
        self._publish_mask()

    def _publish_mask(self) -> None:
        stamp = self.get_clock().now().to_msg()
        if self._rgbd is not None:      # camera:=rgbd: a colour + depth frame instead of a mask
            self._rgbd.publish(stamp)
        else:
            info = self._world.camera_info()
            self._mask_msg = mask_to_image(self._world.render_mask(), stamp)
            self._info_msg = camera_info_msg(info['K'], info['width'], info['height'], stamp)
            self._republish_mask()
        self._last_mask = time.monotonic()
        self._keep_frame_truth(stamp)
        return stamp

    def _render_mask_if_due(self) -> None:
        """interface ur: a fresh mask every mask period (under self._lock)."""
        if time.monotonic() - self._last_mask >= 0.9 * self._mask_period:
            self._publish_mask()

    def _render_mask_when_idle(self) -> None:
        """interface ur's mask timer; while a trajectory runs the world's observer renders."""
        if self._lock.acquire(blocking=False):
            try:
                self._render_mask_if_due()
            finally:
                self._lock.release()

    def _after_motion(self) -> None:
        """interface ur, after a trajectory (under self._lock): the object settles, a new mask."""
        self._world.settle()
        self._observe()
        self._publish_mask()

    # ---- commands ------------------------------------------------------------------------
    def _execute(self, msg: PushCommand) -> PushResult:
        """Run the push (under self._lock)."""
        result = result_for(msg, PushResult.EXECUTED)
        start, end = (msg.start.x, msg.start.y), (msg.end.x, msg.end.y)
        speed = None if msg.speed == 0.0 else msg.speed
        try:
            outcome = self._world.push(start, end, speed)
            if outcome.executed:
                self._observe()
                result.mask_stamp = self._publish_mask()
                self._truth_after[msg.id] = self._truth()
                while len(self._truth_after) > TRUTH_KEPT:
                    self._truth_after.pop(next(iter(self._truth_after)))
        except Exception as e:      # a broken command must not take the driver down
            result.status, result.reason = PushResult.FAILED, f'{type(e).__name__}: {e}'
            return result
        result.status = (PushResult.EXECUTED if outcome.ok else
                         PushResult.FAILED if outcome.executed else PushResult.REJECTED)
        result.reason = outcome.reason
        return result

    # ---- services ------------------------------------------------------------------------
    def _on_reset(self, request, response):
        pose = (request.x, request.y, request.yaw)
        try:
            if not all(math.isfinite(v) for v in pose):
                raise ValueError(f'initial pose {pose} is not finite')
            if abs(request.x) > OBJECT_WORKSPACE or abs(request.y) > OBJECT_WORKSPACE:
                raise ValueError(f'initial position ({request.x:.3f}, {request.y:.3f}) outside '
                                 f'the object workspace |x|, |y| <= {OBJECT_WORKSPACE} m')
            spec, offset = resolve_episode(
                self._specs, request.object_name, request.object_yaml, request.randomize,
                request.seed, list(request.pcom) if request.use_pcom else None)
            if self._ur is not None:                  # the running trajectory ends first
                self._ur.stop_motion(trajectory_follower.Outcome(
                    trajectory_follower.PATH_TOLERANCE_VIOLATED, 'the world was reset (/sim/reset)'))
            with self._commands.exclusive():
                self._reset_world(spec, pose, offset)
                x, y, yaw = self._world.object_pose()
                pcom = self._world.true_pcom()
        except Exception as e:      # a bad request must not take the driver down
            response.success, response.message = False, str(e)
            self.get_logger().warn(f'reset refused: {e}')
            return response
        response.success, response.object_name = True, spec.name
        response.pose, response.pcom = pose_msg(x, y, yaw), point_msg(pcom)
        self.get_logger().info(f"reset: '{spec.name}' at ({x:.3f}, {y:.3f}, {yaw:.2f}), "
                               f'pcom offset ({offset[0]:.3f}, {offset[1]:.3f})')
        return response

    def _truth(self) -> tuple:
        """(pose (x, y, yaw), true PCOM, footprint centroid, episode name), under self._lock."""
        return (self._world.object_pose(), self._world.true_pcom(), self._world.centroid(),
                self._episode_name)

    def _keep_frame_truth(self, stamp) -> None:
        """Remember the state at a camera frame stamped `stamp` (under self._lock)."""
        self._truth_at_frame[stamp_ns(stamp)] = self._truth()
        while len(self._truth_at_frame) > FRAMES_KEPT:
            self._truth_at_frame.pop(next(iter(self._truth_at_frame)))

    def _on_ground_truth(self, request, response):
        frame_ns = stamp_ns(request.mask_stamp)
        with self._lock:
            if request.after_push:
                truth = self._truth_after.get(request.after_push)
            elif frame_ns:
                truth = self._truth_at_frame.get(frame_ns)
            else:
                truth = self._truth()
        if truth is None:
            response.success = False
            response.message = (
                f'no executed push with id {request.after_push} among the last {TRUTH_KEPT}'
                if request.after_push else
                f'no camera frame stamped {request.mask_stamp.sec}.'
                f'{request.mask_stamp.nanosec:09d} among the last {FRAMES_KEPT}')
            return response
        (x, y, yaw), pcom, centroid, name = truth
        response.success, response.object_name = True, name
        response.pose = pose_msg(x, y, yaw)
        response.pcom, response.centroid = point_msg(pcom), point_msg(centroid)
        return response

    # ---- periodic publishers -------------------------------------------------------------
    def _publish_camera_pose(self) -> None:
        if self._rgbd is not None:      # rgbd: the true pose is on /sim/camera_pose
            return
        info = self._world.camera_info()
        msg = PoseStamped()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = TABLE_FRAME
        msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = info['position']
        o = msg.pose.orientation
        o.x, o.y, o.z, o.w = info['quaternion']
        self._camera_pose_pub.publish(msg)

    def _republish_mask(self) -> None:
        """The last mask and its CameraInfo again (same stamp: the same image)."""
        if self._mask_msg is not None:
            self._mask_pub.publish(self._mask_msg)
            self._info_pub.publish(self._info_msg)

    def _idle_refresh(self) -> None:
        if self._lock.acquire(blocking=False):
            try:
                self._observe()
            finally:
                self._lock.release()

    def _publish_joints(self) -> None:
        self._idle_refresh()
        self._send_joints_if_due()

    def _send_joints_if_due(self) -> None:
        with self._cache_lock:
            joints = self._joints
            now = time.monotonic()
            if joints is None or now - self._last_joints < 0.8 * self._joint_period:
                return
            self._last_joints = now
        msg = JointState()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.name = [self._tf_prefix + name for name in joints[0]]
        msg.position, msg.velocity = joints[1].tolist(), joints[2].tolist()
        msg.effort = []
        self._joint_pub.publish(msg)

    def _send_scene_if_due(self) -> None:
        """The RGB view, rendered (under the world lock) only when due and someone subscribes."""
        now = time.monotonic()
        if self._scene_period is None or now - self._last_scene < self._scene_period:
            return
        self._last_scene = now
        if self._scene_pub.get_subscription_count() == 0:
            return
        rgb = self._world.render_scene()
        self._scene_pub.publish(rgb_to_image(rgb, self.get_clock().now().to_msg()))

    def _publish_truth(self) -> None:
        with self._cache_lock:
            pose = self._pose
        if pose is None:
            return
        msg = PoseStamped()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = TABLE_FRAME
        msg.pose = pose_msg(*pose)
        self._truth_pub.publish(msg)

    def shutdown(self) -> None:
        """Stop the worker and close the physics."""
        self._commands.stop()
        if self._worker is not None:
            self._worker.join(timeout=5.0)
        if self._ur is not None:
            self._ur.stop_motion(trajectory_follower.Outcome(
                trajectory_follower.PATH_TOLERANCE_VIOLATED, 'the sim is shutting down'), timeout=2.0)
        with self._lock:
            self._world.close()


def main(args=None):
    rclpy.init(args=args)
    node = SimNode()
    # ur: a running goal and one taking over from it each hold a thread besides timers and services
    executor = MultiThreadedExecutor(num_threads=3 if node.interface == 'push' else 8)
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
