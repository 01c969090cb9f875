"""`ros2 run push_ur tip_position`: where the pusher tip is now, in the robot's `base` frame.

For the robot base calibration (docs/REAL_ROBOT.md): jog or freedrive the arm until the pusher's
tip touches a board corner, then run this. It takes one /joint_states message, computes the tip's
position in `base` by push_ur's forward kinematics (`--ur-type`, `--tool-length`, joint names
with `--tf-prefix`) and prints it; `--append FILE --corner ID` (or `--table X Y Z`) adds the
point to the touched-points file that `calibrate --base-points FILE` fits.
"""
from __future__ import annotations

import argparse
import pathlib
import sys

import numpy as np
import yaml

from push_perception.cli import parse_strict
from push_ur.kinematics import JOINT_NAMES
from push_ur.push_motion import pusher_kinematics
from push_ur.trajectory_msg import joints_by_name


def tip_in_base(ur_type: str, tool_length: float, names, positions, tf_prefix: str = '') -> np.ndarray:
    """The pusher tip (3,) in `base` for a JointState's names and positions; ValueError when a
    joint of the arm is missing or not finite."""
    q = joints_by_name(names, positions, JOINT_NAMES, tf_prefix)
    if q is None:
        raise ValueError(f"the joint states lack the arm's joints {[tf_prefix + n for n in JOINT_NAMES]} "
                         f'(got {list(names)})')
    return pusher_kinematics(ur_type, tool_length).fk_tip(q)[:3, 3]


def append_point(path: pathlib.Path, base_xyz, corner: int | None = None, table_xyz=None) -> int:
    """Add a touched point to the YAML file `path` (created if missing); returns the point count."""
    data = yaml.safe_load(path.read_text()) if path.exists() else None
    data = data or {'points': []}
    if not isinstance(data.get('points'), list):
        raise ValueError(f'{path} has no list under points:')
    point = {'base': [round(float(v), 6) for v in base_xyz]}
    if corner is not None:
        point['corner'] = int(corner)
    else:
        point['table'] = [float(v) for v in table_xyz]
    data['points'].append(point)
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return len(data['points'])


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='tip_position', description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--ur-type', default='ur10', help='arm model of the kinematics (ur10, ur10e, ...)')
    p.add_argument('--tool-length', type=float, default=0.20, help='tool0 to the pusher tip (m)')
    p.add_argument('--tf-prefix', default='', help="prefix of the joint names")
    p.add_argument('--timeout', type=float, default=10.0, help='s to wait for /joint_states')
    p.add_argument('--append', type=pathlib.Path, default=None, metavar='FILE',
                   help='add the point to this touched-points YAML (calibrate --base-points)')
    where = p.add_mutually_exclusive_group()
    where.add_argument('--corner', type=int, default=None, help="the board corner's id the tip touches")
    where.add_argument('--table', type=float, nargs=3, default=None, metavar=('X', 'Y', 'Z'),
                       help='the touched point in table (m)')
    return p


def wait_joint_state(timeout: float):
    """One /joint_states message, or None after timeout s."""
    import rclpy
    from sensor_msgs.msg import JointState
    rclpy.init()
    try:
        node = rclpy.create_node('tip_position')
        got = []
        node.create_subscription(JointState, '/joint_states', got.append, 10)
        executor = rclpy.executors.SingleThreadedExecutor()
        executor.add_node(node)
        import time
        deadline = time.monotonic() + timeout
        while not got and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        return got[0] if got else None
    finally:
        rclpy.try_shutdown()


def main(argv=None) -> int:
    p = parser()
    args = parse_strict(p, argv)
    if args.append is not None and args.corner is None and args.table is None:
        p.error('--append needs --corner ID or --table X Y Z')
    msg = wait_joint_state(args.timeout)
    if msg is None:
        print(f'tip_position: no /joint_states within {args.timeout:.0f} s', file=sys.stderr)
        return 1
    try:
        tip = tip_in_base(args.ur_type, args.tool_length, msg.name, msg.position, args.tf_prefix)
    except ValueError as err:
        print(f'tip_position: {err}', file=sys.stderr)
        return 1
    print(f'pusher tip in base: [{tip[0]:.4f}, {tip[1]:.4f}, {tip[2]:.4f}] m')
    if args.append is not None:
        n = append_point(args.append, tip, args.corner, args.table)
        print(f'added to {args.append} ({n} points)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
