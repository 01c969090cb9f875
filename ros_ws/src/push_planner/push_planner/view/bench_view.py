"""`python -m push_planner.view.bench_view` (make bench): what the live view costs the planner.

One graph (bringup, the sim in fast mode) and goals in pairs, the view stopped for one goal of a
pair and running (with --save) for the other, in the order ABBA... so that a drift of the machine
falls on both alike. Per push, the decision time is the planner's command stamp minus the stamp of
the mask after the previous push (PushResult.mask_stamp): perception and planning of the next push.
Prints the mean decision time per goal with and without the view and their paired difference over
the pairs, with its bootstrap interval (bench lines, push_planner.bench.emit).
"""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile

import numpy as np

DOMAIN = 216
PAIRS = 6
GOALS = [(0.06, 0.02, 0.6), (-0.04, -0.03, -0.6)] * PAIRS   # x, y, turn: alternate, so each needs pushes
VIEW_START = 5.0         # s for the view to start and match before its first goal
GOAL_TIMEOUT = 12.0      # s per goal: a goal still running then is preempted by the next
START_TIMEOUT = 60.0


def decision_times(arrivals) -> list[float]:
    """ms from each executed push's mask to the next command, from ('r', PushResult) and
    ('c', PushCommand) in arrival order."""
    from push_msgs.msg import PushResult
    from push_perception.ros_io import stamp_ns
    times, last = [], None
    for kind, msg in arrivals:
        if kind == 'r':
            last = stamp_ns(msg.mask_stamp) if msg.status == PushResult.EXECUTED else None
        elif last:
            times.append((stamp_ns(msg.header.stamp) - last) / 1e6)
            last = None
    return times


def main() -> int:
    from push_msgs.msg import PushCommand, PushResult

    from push_perception.qos import RELIABLE
    from push_planner.bench.emit import emit
    from push_planner.evaluation.statistics import paired
    from push_planner.nodes.bringup import stop_group
    from push_planner.nodes.graph_client import GraphClient, graph_env, start_bringup
    from push_planner.nodes.stop_with_parent import guarded

    graph = start_bringup(DOMAIN, ['--sim-args', 'mode:=fast', 'object:=arrow', 'initial_x:=-0.02',
                                   'initial_y:=0.0', 'seed:=3'], subprocess.DEVNULL)
    client = GraphClient(DOMAIN, 'bench_view')
    arrivals = []                       # ('r', result) and ('c', command) in arrival order
    client.node.create_subscription(PushResult, '/push/result', lambda m: arrivals.append(('r', m)), RELIABLE)
    client.node.create_subscription(PushCommand, '/push/command', lambda m: arrivals.append(('c', m)), RELIABLE)
    per_goal, view = [], None
    tmp = tempfile.TemporaryDirectory(prefix='bench_view_')
    try:
        if not client.spin_until(lambda: graph.poll() is not None or (client.poses and client.graph_up()),
                                 START_TIMEOUT) or graph.poll() is not None:
            print('bench_view: the graph did not come up', file=sys.stderr)
            return 1
        client.spin_until(lambda: False, 2.0)
        for i, (x, y, turn) in enumerate(GOALS):
            with_view = i % 4 in (1, 2)                     # A B B A A B B A: the view runs for B B
            if with_view and view is None:
                view = subprocess.Popen(guarded([sys.executable, '-m', 'push_planner.view.node', '--port', '0',
                                                 '--save', os.path.join(tmp.name, f'view{i}.mcap')]),
                                        env=graph_env(DOMAIN), stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL, start_new_session=True)
                client.spin_until(lambda: False, VIEW_START)
            last = client.newest_goal()
            arrivals.clear()
            client.send_goal(x, y, client.tracked_pose()[2] + turn)
            client.wait_final(last, GOAL_TIMEOUT)
            times = decision_times(arrivals)
            per_goal.append((with_view, float(np.mean(times)) if times else float('nan'), len(times)))
            if view is not None and i % 4 == 2:
                stop_group(view, 10.0)
                view = None
        with_ms = [m for w, m, _ in per_goal if w]
        without_ms = [m for w, m, _ in per_goal if not w]
        for name, rows in (('with', [g for g in per_goal if g[0]]), ('without', [g for g in per_goal if not g[0]])):
            pushes = sum(n for _, _, n in rows)
            mean = sum(m * n for _, m, n in rows if n) / pushes if pushes else float('nan')
            emit(f'view_decision_ms_{name}_view_mean', mean, 'ms')
            emit(f'view_decision_pushes_{name}_view', pushes, 'pushes')
        d = paired(with_ms, without_ms)
        emit('view_decision_ms_overhead_paired', d['diff'], 'ms')
        emit('view_decision_ms_overhead_paired_low', d['low'], 'ms')
        emit('view_decision_ms_overhead_paired_high', d['high'], 'ms')
        emit('view_decision_goal_pairs', d['n'], 'pairs')
        return 0 if d['n'] else 1
    finally:
        client.close()
        for proc in (view, graph):
            if proc is not None:
                stop_group(proc, 10.0)
        tmp.cleanup()


if __name__ == '__main__':
    sys.exit(main())
