"""ROS messages of the push_ur driver: a PushMotion as a JointTrajectory and as RViz markers,
joint states mapped by name, and FollowJointTrajectory error codes by name."""
import numpy as np
from builtin_interfaces.msg import Duration
from control_msgs.action import FollowJointTrajectory
from geometry_msgs.msg import Point
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from visualization_msgs.msg import Marker, MarkerArray

from push_perception.contract import TABLE_FRAME

ERROR_NAMES = {getattr(FollowJointTrajectory.Result, n): n for n in dir(FollowJointTrajectory.Result)
               if n.isupper() and isinstance(getattr(FollowJointTrajectory.Result, n), int)}


def error_code_name(code: int) -> str:
    """The FollowJointTrajectory result constant's name ('UNKNOWN_ERROR_CODE_7' if none)."""
    return ERROR_NAMES.get(int(code), f'UNKNOWN_ERROR_CODE_{int(code)}')


def duration_msg(seconds: float) -> Duration:
    ns = int(round(float(seconds) * 1e9))
    return Duration(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def joint_trajectory(motion, tf_prefix: str = '') -> JointTrajectory:
    """The motion's joint path with `<tf_prefix>` joint names and a zero header stamp (the
    controller starts it on receipt)."""
    msg = JointTrajectory()
    msg.joint_names = [tf_prefix + name for name in motion.joint_names]
    positions = np.asarray(motion.positions, dtype=float)
    velocities = np.asarray(motion.velocities, dtype=float)
    for q, qd, t in zip(positions, velocities, np.asarray(motion.times, dtype=float)):
        msg.points.append(JointTrajectoryPoint(positions=q.tolist(), velocities=qd.tolist(),
                                               time_from_start=duration_msg(t)))
    return msg


def tip_path_markers(motion, stamp, namespace: str = 'push_ur') -> MarkerArray:
    """The planned tip path (every trajectory point) as one LINE_STRIP in `table`, id 0."""
    line = Marker(type=Marker.LINE_STRIP, action=Marker.ADD, ns=namespace, id=0)
    line.header.frame_id, line.header.stamp = TABLE_FRAME, stamp
    line.pose.orientation.w = 1.0
    line.scale.x = 0.003
    line.color.r, line.color.g, line.color.b, line.color.a = 0.1, 0.6, 1.0, 0.9
    path = np.asarray(motion.tip_path, dtype=float).reshape(-1, 3)
    line.points = [Point(x=float(x), y=float(y), z=float(z)) for x, y, z in path]
    return MarkerArray(markers=[line])


def joints_by_name(names, positions, wanted, tf_prefix: str = '') -> np.ndarray | None:
    """Positions of the joints `wanted` (names without prefix) from a JointState's names and
    positions, looked up as `<tf_prefix><name>`; None when one is missing or not finite."""
    index = {n: i for i, n in enumerate(names)}
    out = []
    for name in wanted:
        i = index.get(tf_prefix + name)
        if i is None or i >= len(positions):
            return None
        out.append(float(positions[i]))
    q = np.asarray(out)
    return q if np.all(np.isfinite(q)) else None
