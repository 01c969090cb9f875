"""What the node graph costs at rest: CPU of each node process, in % of one core, over a window
in which the graph is up and no goal is given.

Three graphs, each on its own ROS domain: the fast sim (`bringup --sim-args mode:=fast`), the
real-robot stack on the sim (`bringup --robot ur --camera rgbd`: push_ur's driver, the sim as
ur_robot_driver and a RealSense, rgbd_mask), and the arm alone with /joint_states at 500 Hz, an
e-Series' rate (the sim publishing that fast is most of it). Prints one JSON line {"name", "value", "unit"} per
node and per graph (scripts/run_bench.py collects them into bench/results.json).
"""
from __future__ import annotations

import argparse
import os
import time

from push_perception.cli import parse_strict
from push_planner.bench.emit import emit
from push_planner.nodes.bringup import stop_group
from push_planner.nodes.graph_client import GraphClient, start_bringup

GRAPHS = {'fast_sim': (141, ['--sim-args', 'mode:=fast', 'object:=arrow', 'seed:=3']),
          'ur_rgbd': (142, ['--robot', 'ur', '--camera', 'rgbd', '--sim-args', 'object:=arrow', 'seed:=3']),
          'ur_500hz': (144, ['--robot', 'ur', '--sim-args', 'object:=arrow', 'seed:=3', 'joint_state_rate:=500'])}
TICK = os.sysconf('SC_CLK_TCK')


def group_cpu(session: int) -> dict[str, float]:
    """CPU seconds so far of each process in `session`, by its program's name."""
    out = {}
    for pid in filter(str.isdigit, os.listdir('/proc')):
        try:
            with open(f'/proc/{pid}/stat') as f:
                fields = f.read().rsplit(')', 1)[1].split()
            if int(fields[3]) != session:        # field 6 of stat: the session id
                continue
            with open(f'/proc/{pid}/cmdline', 'rb') as f:
                argv = f.read().split(b'\0')
        except (OSError, IndexError, ValueError):
            continue
        program = os.path.basename((argv[1] if len(argv) > 1 and argv[1] else argv[0]).decode())
        name = 'bringup' if program == '-m' else program
        out[name] = out.get(name, 0.0) + (int(fields[11]) + int(fields[12])) / TICK
    return out


def measure(name: str, settle: float, window: float) -> None:
    domain, args = GRAPHS[name]
    with open(os.devnull, 'w') as log:
        proc = start_bringup(domain, args, log)
    try:
        with GraphClient(domain, 'bench_idle') as client:
            if not client.spin_until(lambda: client.poses and client.graph_up(), 180.0):
                raise RuntimeError(f'{name}: the graph did not come up in 180 s')
        time.sleep(settle)
        before, t0 = group_cpu(proc.pid), time.monotonic()
        time.sleep(window)
        after, elapsed = group_cpu(proc.pid), time.monotonic() - t0
    finally:
        stop_group(proc, 20.0)
    shares = {node: 100.0 * (after[node] - before.get(node, 0.0)) / elapsed for node in after}
    for node, share in sorted(shares.items()):
        emit(f'idle_graph.{name}.{node}', share, '% of a core', 1)
    emit(f'idle_graph.{name}.total', sum(shares.values()), '% of a core', 1)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--graphs', nargs='*', default=list(GRAPHS), choices=list(GRAPHS))
    parser.add_argument('--settle', type=float, default=5.0, help='s after the graph is up')
    parser.add_argument('--window', type=float, default=20.0, help='s measured')
    args = parse_strict(parser, argv)
    for name in args.graphs:
        measure(name, args.settle, args.window)


if __name__ == '__main__':
    main()
