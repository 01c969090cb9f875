"""make soak: consecutive episodes through the node graph (sim in fast mode), with the resources
each node holds before and after.

Starts `bringup` on its own ROS domain, then for each episode resets the world (/sim/reset: a
novel object at a random pose), sends a random goal on /push/goal (its yaw composed, as a user
would, on the /push/object_pose of a mask stamped after the reset) and waits for the episode to
end; success is judged on ground truth (/sim/ground_truth: true centroid within 5 cm of the goal,
turn within 10 deg). Resident memory, threads and open file descriptors of every node are read
from /proc after the warm-up episodes (`--warmup`, 30: models loaded, and the sim's memory,
which grows by ~20 MB over its first few tens of resets at most and then stays flat) and after
the last; the report also gives the growth from the first episode, every node's memory after
each episode and its slope after the warm-up (kB per episode). Writes a JSON report; exits 1 if
a node died or the memory of one grew by 10 % or more after the warm-up.

    python -m push_planner.bench.soak --episodes 100 --out bench/soak.json
"""
from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import sys
import time

import numpy as np

from push_planner.nodes.bringup import stop_group
from push_planner.nodes.graph_client import GraphClient, start_bringup

NODES = ('sim', 'perception', 'ppe', 'planner')
OBJECTS = ('arrow', 'u_block', 'j_hook', 'half_disk')
MAX_GROWTH = 0.10


def process_stats(pid: int) -> dict:
    """Resident memory (kB), threads and open file descriptors of a process, from /proc."""
    fields = {}
    with open(f'/proc/{pid}/status') as f:
        for line in f:
            key, _, value = line.partition(':')
            fields[key] = value.split()
    return {'rss_kb': int(fields['VmRSS'][0]), 'threads': int(fields['Threads'][0]),
            'fds': len(os.listdir(f'/proc/{pid}/fd'))}


def node_pids(parent: int) -> dict:
    """{node name: pid} of bringup's children, named by their executable."""
    pids = {}
    for task in os.listdir(f'/proc/{parent}/task'):
        with open(f'/proc/{parent}/task/{task}/children') as f:
            for child in f.read().split():
                with open(f'/proc/{child}/cmdline', 'rb') as c:
                    argv = c.read().split(b'\0')
                name = next((n for n in NODES for a in argv[:2] if a.decode().endswith(f'/{n}')), None)
                if name:
                    pids[name] = int(child)
    return pids


def growth(before: dict, after: dict) -> dict:
    """Relative change of each node's memory, threads and descriptors."""
    return {n: {k: (after[n][k] - before[n][k]) / before[n][k] for k in before[n]} for n in before}


def rss_slope(trace: list[dict]) -> dict:
    """Each node's least-squares RSS slope over the episodes of `trace` (kB per episode): near
    zero where its memory has levelled off, the leak rate where it has not."""
    if len(trace) < 2:
        return {}
    x = np.arange(len(trace), dtype=float)
    return {n: float(np.polyfit(x, [t[n] for t in trace], 1)[0]) for n in trace[0]}


def episode(client: GraphClient, rng, timeout: float) -> dict:
    """One reset + goal; the outcome on ground truth and the planner's."""
    from push_planner.planning.goal import Goal, truth_errors
    obj = str(rng.choice(OBJECTS))
    start = (float(rng.uniform(-0.1, 0.1)), float(rng.uniform(-0.1, 0.1)), float(rng.uniform(-3, 3)))
    requested = client.node.get_clock().now().nanoseconds
    client.reset(client.reset_request(object_name=obj, x=start[0], y=start[1], yaw=start[2],
                                      seed=int(rng.integers(1 << 30))))
    client.spin_until(lambda: False, 1.0)                 # masks of the new scene reach the planner
    before = client.ground_truth()
    goal = Goal(float(rng.uniform(-0.12, 0.12)), float(rng.uniform(-0.12, 0.12)),
                float(rng.uniform(-math.pi / 2, math.pi / 2)))
    tracked = client.tracked_pose(after_ns=requested)[2]  # a mask of the new scene: not a stale one
    last = client.newest_goal()
    t0 = time.monotonic()
    client.send_goal(goal.x, goal.y, tracked + goal.yaw)  # the turn, on the tracked yaw, as a user would
    status = client.wait_final(last, timeout)
    pos, yaw = truth_errors(before, client.ground_truth(), goal)
    return {'object': obj, 'start': start, 'goal': [goal.x, goal.y, goal.yaw],
            'reached': bool(status and pos <= 0.05 and yaw <= math.radians(10)),
            'true_position_error_m': pos, 'true_orientation_error_deg': math.degrees(yaw),
            'planner_outcome': status.outcome if status else None,
            'reason': status.reason if status else f'no end within {timeout:.0f} s',
            'pushes': status.total_steps if status else None, 'seconds': time.monotonic() - t0}


def run(args) -> int:
    with open(args.log, 'w') as log:
        bringup = start_bringup(args.domain_id, ['--sim-args', 'mode:=fast', 'object:=arrow'], log)
    soak = GraphClient(args.domain_id, 'soak')
    rng = np.random.default_rng(args.seed)
    episodes, first, before, trace = [], None, None, []
    try:
        assert soak.spin_until(soak.graph_up, 120), 'graph not up'
        soak.spin_until(lambda: False, 3.0)
        pids = node_pids(bringup.pid)
        assert set(pids) == set(NODES), f'nodes found: {pids}'
        for k in range(args.episodes):
            episodes.append(episode(soak, rng, args.timeout))
            e = episodes[-1]
            print(f"episode {k + 1}/{args.episodes}: {e['object']} {'reached' if e['reached'] else 'missed'} "
                  f"({e['true_position_error_m'] * 100:.1f} cm, {e['true_orientation_error_deg']:.1f} deg, "
                  f"{e['pushes']} pushes, {e['seconds']:.1f} s) {e['reason']}", flush=True)
            if bringup.poll() is not None:
                break
            trace.append({n: process_stats(p)['rss_kb'] for n, p in pids.items()})
            if k == 0:
                first = {n: process_stats(p) for n, p in pids.items()}
            if k == min(args.warmup, args.episodes) - 1:
                before = {n: process_stats(p) for n, p in pids.items()}
        alive = bringup.poll() is None
        after = {n: process_stats(p) for n, p in pids.items()} if alive else None
    finally:
        soak.close()
        stop_group(bringup, 20.0)
    change = growth(before, after) if alive and before else None
    ok = alive and change is not None and all(c['rss_kb'] < MAX_GROWTH for c in change.values())
    report = {'episodes': len(episodes), 'reached': sum(e['reached'] for e in episodes),
              'success_rate': sum(e['reached'] for e in episodes) / max(len(episodes), 1),
              'mean_seconds': float(np.mean([e['seconds'] for e in episodes])) if episodes else None,
              'all_nodes_alive': alive, 'warmup_episodes': args.warmup, 'after_warmup': before,
              'after_last_episode': after, 'growth': change,
              'growth_from_first_episode': growth(first, after) if alive and first else None, 'max_rss_growth_allowed': MAX_GROWTH, 'ok': ok, 'seed': args.seed,
              'rss_kb_after_each_episode': trace,
              'rss_kb_per_episode_after_warmup': rss_slope(trace[args.warmup:]),
              'per_episode': episodes}
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2) + '\n')
    print(f"soak: {report['reached']}/{report['episodes']} reached on ground truth; nodes alive: {alive}; "
          f"RSS growth {json.dumps({n: round(c['rss_kb'] * 100, 1) for n, c in (change or {}).items()})} %; "
          f'wrote {out}')
    return 0 if ok else 1


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--episodes', type=int, default=100)
    parser.add_argument('--timeout', type=float, default=120.0, help='seconds one episode may take')
    parser.add_argument('--warmup', type=int, default=30, help='episodes before the first reading')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--domain-id', type=int, default=88)
    parser.add_argument('--out', default='bench/soak.json')
    parser.add_argument('--log', default='/tmp/soak_graph.log', help="the nodes' output")
    return run(parser.parse_args(argv))


if __name__ == '__main__':
    sys.exit(main())
