"""`python -m push_planner.view.bench_view` (make bench): what the live view costs the planner.

One graph (bringup, the sim in fast mode) and goals in pairs, the view stopped for one goal of a
pair and running (with --save) for the other, in the order ABBA... so that a drift of the machine
falls on both alike. Per push, the decision time is the planner's command stamp minus the stamp of
the mask after the previous push (PushResult.mask_stamp): perception and planning of the next push.
Prints the medians with and without the view and their difference (bench lines, push_planner.bench.emit).
"""
from __future__ import annotations

import math
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time

DOMAIN = 216
GOALS = [(0.06, 0.02, 0.6), (-0.04, -0.03, -0.6)] * 4      # x, y, turn: alternate, so each needs pushes
VIEW_START = 5.0         # s for the view to start and match before its first goal
GOAL_TIMEOUT = 12.0      # s per goal: a goal still running then is preempted by the next
START_TIMEOUT = 60.0


def _env() -> dict:
    env = dict(os.environ, ROS_DOMAIN_ID=str(DOMAIN), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    env.pop('ROS_LOCALHOST_ONLY', None)
    return env


def _stop(proc: subprocess.Popen) -> None:
    from push_planner.nodes.bringup import stop_group
    stop_group(proc, 10.0)


def main() -> int:
    os.environ.update(_env())
    import rclpy
    from geometry_msgs.msg import PoseStamped
    from push_msgs.msg import PlannerStatus, PushCommand, PushResult
    from rclpy.executors import SingleThreadedExecutor

    from push_perception.qos import LATCHED, RELIABLE, REQUESTS
    from push_perception.transforms import quaternion_from_yaw, yaw_from_quaternion
    from push_planner.bench.emit import emit
    from push_planner.nodes.stop_with_parent import guarded
    from push_planner.view.model import stamp_ns

    graph = subprocess.Popen(guarded([sys.executable, '-m', 'push_planner.nodes.bringup', '--sim-args',
                                      'mode:=fast', 'object:=arrow', 'initial_x:=-0.02', 'initial_y:=0.0',
                                      'seed:=3']),
                             env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             start_new_session=True)
    rclpy.init()
    node = rclpy.create_node('bench_view')
    lock, state = threading.Lock(), {'mask': {}, 'times': [], 'pose': None, 'status': None}

    def on_result(msg):
        with lock:
            state['mask'][msg.id] = stamp_ns(msg.mask_stamp)
            state['last'] = stamp_ns(msg.mask_stamp) if msg.status == PushResult.EXECUTED else None

    def on_command(msg):
        with lock:
            last = state.get('last')
            if last:
                state['times'].append((stamp_ns(msg.header.stamp) - last) / 1e6)
            state['last'] = None

    def on_status(msg):
        with lock:
            state['status'] = msg

    def on_pose(msg):
        with lock:
            state['pose'] = msg

    node.create_subscription(PushResult, '/push/result', on_result, RELIABLE)
    node.create_subscription(PushCommand, '/push/command', on_command, RELIABLE)
    node.create_subscription(PlannerStatus, '/push/status', on_status, REQUESTS)
    node.create_subscription(PoseStamped, '/push/object_pose', on_pose, LATCHED)
    goals = node.create_publisher(PoseStamped, '/push/goal', REQUESTS)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    threading.Thread(target=executor.spin, daemon=True).start()
    samples, view = {'with': [], 'without': []}, None
    tmp = tempfile.TemporaryDirectory(prefix='bench_view_')
    try:
        deadline = time.monotonic() + START_TIMEOUT
        while not (state['pose'] is not None and goals.get_subscription_count() >= 1
                   and node.count_publishers('/push/pcom') >= 1):
            if time.monotonic() > deadline or graph.poll() is not None:
                print('bench_view: the graph did not come up', file=sys.stderr)
                return 1
            time.sleep(0.2)
        time.sleep(2.0)
        for i, (x, y, turn) in enumerate(GOALS):
            with_view = i % 4 in (1, 2)                     # A B B A A B B A: the view runs for B B
            if with_view and view is None:
                view = subprocess.Popen(guarded([sys.executable, '-m', 'push_planner.view.node', '--port', '0',
                                                 '--save', os.path.join(tmp.name, f'view{i}.mcap')]),
                                        env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                        start_new_session=True)
                time.sleep(VIEW_START)
            with lock:
                q = state['pose'].pose.orientation
                yaw = yaw_from_quaternion(q.x, q.y, q.z, q.w) + turn
                state['times'], state['last'] = [], None
            msg = PoseStamped()
            msg.header.frame_id = 'table'
            msg.pose.position.x, msg.pose.position.y = x, y
            o = msg.pose.orientation
            o.x, o.y, o.z, o.w = quaternion_from_yaw(yaw)
            goals.publish(msg)
            end = time.monotonic() + GOAL_TIMEOUT
            time.sleep(0.5)
            while time.monotonic() < end:
                s = state['status']
                if s is not None and s.outcome != PlannerStatus.OUTCOME_NONE and abs(s.goal.x - x) < 1e-6:
                    break
                time.sleep(0.1)
            with lock:
                samples['with' if with_view else 'without'] += state['times']
            if view is not None and i % 4 == 2:
                _stop(view)
                view = None
        for name, values in samples.items():
            if values:
                emit(f'view_decision_ms_{name}_view_median', statistics.median(values), 'ms')
            emit(f'view_decision_pushes_{name}_view', len(values), 'pushes')
        if samples['with'] and samples['without']:
            emit('view_decision_ms_overhead_median',
                 statistics.median(samples['with']) - statistics.median(samples['without']), 'ms')
        return 0 if samples['with'] and samples['without'] else 1
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
        for proc in (view, graph):
            if proc is not None:
                _stop(proc)
        tmp.cleanup()


if __name__ == '__main__':
    sys.exit(main())
