"""The one client of the node graph from outside, as a user drives it: start `bringup`, reset the
world, read the sim's ground truth, send goals on /push/goal and wait for their outcome on
/push/status. The demo, the soak, `evaluate --via-ros` and the tests use it.

`GraphClient` is one node in an rclpy context of its own on a given ROS domain, spun by its
caller (`spin_until`), so that messages arrive in order on the caller's thread: `events` holds
the /push/status and /push/result messages in arrival order, `statuses` the statuses alone,
`poses` the planner's tracked /push/object_pose. `check` (optional) is called while spinning and
raises when the processes behind the graph died.
"""
from __future__ import annotations

import os
import subprocess
import sys
import time

from push_perception.contract import TABLE_FRAME
from push_perception.ros_io import stamp_ns
from push_perception.transforms import quaternion_from_yaw, yaw_from_quaternion
from push_planner.nodes.stop_with_parent import guarded


def graph_env(domain_id: int, **extra) -> dict:
    """The environment of a graph on its own domain, discovered on this machine only."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1', **extra)
    env.pop('ROS_LOCALHOST_ONLY', None)
    return env


def start_bringup(domain_id: int, args: list, log=None, **env) -> subprocess.Popen:
    """`bringup` with `args` in a process group of its own (stop it with bringup.stop_group);
    its output into the open file `log` (None: this process's)."""
    return subprocess.Popen(guarded([sys.executable, '-m', 'push_planner.nodes.bringup', *args]),
                            env=graph_env(domain_id, **env), stdout=log,
                            stderr=subprocess.STDOUT if log is not None else None, start_new_session=True)


class GraphClient:
    """Goals in, statuses, results and tracked poses out; resets and ground truth by service."""

    def __init__(self, domain_id: int, name: str = 'graph_client', reset_service: str = '/sim/reset',
                 check=None):
        import rclpy
        from geometry_msgs.msg import PoseStamped
        from push_msgs.msg import PlannerStatus, PushResult
        from push_msgs.srv import GetGroundTruth, ResetEpisode
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        self._types = {'PoseStamped': PoseStamped, 'PlannerStatus': PlannerStatus,
                       'GetGroundTruth': GetGroundTruth, 'ResetEpisode': ResetEpisode}
        self.check = check
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        reliable = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.events: list = []          # /push/status and /push/result, in arrival order
        self.statuses: list = []
        self.poses: list = []
        n = self.node
        self.goal_pub = n.create_publisher(PoseStamped, '/push/goal', reliable)
        n.create_subscription(PlannerStatus, '/push/status', self._on_status, reliable)
        n.create_subscription(PushResult, '/push/result', self.events.append, reliable)
        n.create_subscription(PoseStamped, '/push/object_pose', self.poses.append, latched)
        self.reset_client = n.create_client(ResetEpisode, reset_service)
        self.truth_client = n.create_client(GetGroundTruth, '/sim/ground_truth')
        self.goals_sent = 0

    def _on_status(self, msg) -> None:
        self.events.append(msg)
        self.statuses.append(msg)

    # ---- waiting ------------------------------------------------------------------------
    def spin_until(self, predicate, timeout: float) -> bool:
        """Spins until predicate() is true (True) or timeout s passed (its last value)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate():
                return True
            if self.check is not None:
                self.check()
            self.executor.spin_once(timeout_sec=0.05)
        return bool(predicate())

    def graph_up(self, ppe: bool = True) -> bool:
        """The planner takes goals, publishes statuses and sees object states; the PPE runs."""
        n = self.node
        return (self.goal_pub.get_subscription_count() >= 1 and n.count_publishers('/push/status') >= 1
                and n.count_publishers('/push/object_state') >= 1
                and (not ppe or n.count_publishers('/push/pcom') >= 1))

    def call(self, client, request, timeout: float = 30.0):
        """The service's answer; RuntimeError when it is not there or does not answer in time."""
        if not self.spin_until(client.service_is_ready, timeout):
            raise RuntimeError(f'{client.srv_name} is not available')
        future = client.call_async(request)
        if not self.spin_until(future.done, timeout):
            raise RuntimeError(f'{client.srv_name} did not answer within {timeout:.0f} s')
        return future.result()

    # ---- the world ----------------------------------------------------------------------
    def reset(self, request):
        """Resets the world (a ResetEpisode request); RuntimeError when it is refused."""
        answer = self.call(self.reset_client, request)
        if not answer.success:
            raise RuntimeError(f'{self.reset_client.srv_name} refused: {answer.message}')
        return answer

    def reset_request(self, **fields):
        return self._types['ResetEpisode'].Request(**fields)

    def ground_truth(self, after_push: int = 0, mask_stamp=None) -> tuple[float, float, float]:
        """The object's true (centroid x, y, yaw) in `table` now, right after the executed push
        with id `after_push`, or when the frame stamped `mask_stamp` was rendered (the sim's)."""
        request = self._types['GetGroundTruth'].Request(after_push=after_push)
        if mask_stamp is not None:
            request.mask_stamp = mask_stamp
        r = self.call(self.truth_client, request)
        if not r.success:
            raise RuntimeError(f'/sim/ground_truth: {r.message}')
        q = r.pose.orientation
        return float(r.centroid.x), float(r.centroid.y), yaw_from_quaternion(q.x, q.y, q.z, q.w)

    def tracked_pose(self, after_ns: int = 0, timeout: float = 10.0):
        """The planner's newest /push/object_pose of a mask stamped after `after_ns`: (x, y, yaw)."""
        def newest():
            fresh = [p for p in self.poses if stamp_ns(p.header.stamp) > after_ns]
            return fresh[-1] if fresh else None
        if not self.spin_until(lambda: newest() is not None, timeout):
            raise RuntimeError(f'no /push/object_pose of a mask after {after_ns} ns within {timeout:.0f} s')
        p = newest().pose
        q = p.orientation
        return p.position.x, p.position.y, yaw_from_quaternion(q.x, q.y, q.z, q.w)

    # ---- goals ----------------------------------------------------------------------------
    def send_goal(self, x: float, y: float, yaw: float) -> None:
        """Publishes a goal pose in `table` (yaw absolute in the tracked frame of /push/object_pose)."""
        msg = self._types['PoseStamped']()
        msg.header.frame_id = TABLE_FRAME
        msg.header.stamp = self.node.get_clock().now().to_msg()
        msg.pose.position.x, msg.pose.position.y = float(x), float(y)
        o = msg.pose.orientation
        o.x, o.y, o.z, o.w = quaternion_from_yaw(yaw)
        self.goal_pub.publish(msg)
        self.goals_sent += 1

    def newest_goal(self) -> int:
        """The id of the newest goal the planner has answered (0 before any)."""
        return max((s.goal_id for s in self.statuses), default=0)

    def final_status(self, after_goal: int = 0, where=None):
        """The first final status (STAGE_DONE) of a goal newer than `after_goal` (and, given
        `where(status)`, one it accepts), else None."""
        done = self._types['PlannerStatus'].STAGE_DONE
        return next((s for s in self.statuses if s.goal_id > after_goal and s.stage == done
                     and (where is None or where(s))), None)

    def wait_final(self, after_goal: int, timeout: float, where=None):
        """Spins until final_status(after_goal, where) comes; it, or None after timeout s."""
        self.spin_until(lambda: self.final_status(after_goal, where) is not None, timeout)
        return self.final_status(after_goal, where)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()

    def __enter__(self):
        return self

    def __exit__(self, *_exc):
        self.close()
