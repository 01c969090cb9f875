"""Timing of push_ur's kinematics and push planning (UR10, the sim's base pose, one core).

Prints one JSON line {"name", "value", "unit"} per figure, which scripts/run_bench.py (make bench)
collects into bench/results.json: one IK solve (median over random reachable poses, us), the nearest
solution, batched IK per pose, and planning one push (median and worst, ms) from the parked pose
for random 5-10 cm pushes with start and end inside |x|, |y| <= 0.25 m.
"""
import argparse
import json
import math
import time

import numpy as np

from push_perception.cli import parse_strict
from push_ur.kinematics import UrKinematics, warm
from push_ur.push_motion import PARKED, MotionError, plan_push, pusher_kinematics


def _each(fn, items) -> np.ndarray:
    """Seconds of fn(item) for each item."""
    out = np.empty(len(items))
    for k, item in enumerate(items):
        t0 = time.perf_counter()
        fn(item)
        out[k] = time.perf_counter() - t0
    return out


def _pushes(rng, n: int, half: float = 0.25) -> list[tuple[np.ndarray, np.ndarray]]:
    pushes = []
    while len(pushes) < n:
        start = rng.uniform(-half, half, 2)
        angle, length = rng.uniform(-math.pi, math.pi), rng.uniform(0.05, 0.10)
        end = start + length * np.array([math.cos(angle), math.sin(angle)])
        if np.all(np.abs(end) <= half):
            pushes.append((start, end))
    return pushes


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--poses', type=int, default=5000, help='random poses for the IK timing')
    parser.add_argument('--pushes', type=int, default=200, help='random pushes for the planning timing')
    parser.add_argument('--seed', type=int, default=0)
    args = parse_strict(parser, argv)
    rng = np.random.default_rng(args.seed)

    def emit(name: str, value: float, unit: str) -> None:
        print(json.dumps({'name': name, 'value': round(float(value), 4), 'unit': unit}), flush=True)

    t0 = time.perf_counter()
    warm()
    emit('push_ur_compile', time.perf_counter() - t0, 's')
    kin = UrKinematics('ur10')
    q = rng.uniform(kin.lower, kin.upper, (args.poses, 6))
    poses = kin.fk(q)
    refs = q + rng.normal(0.0, 0.01, q.shape)
    emit('ur10_ik_one_pose_median', np.median(_each(kin.ik, poses)) * 1e6, 'us')
    emit('ur10_ik_nearest_median', np.median(_each(lambda k: kin.ik_nearest(poses[k], refs[k]),
                                                   range(len(poses)))) * 1e6, 'us')
    kin.ik_batch(poses[:2])
    t0 = time.perf_counter()
    kin.ik_batch(poses)
    emit('ur10_ik_batched_per_pose', (time.perf_counter() - t0) / len(poses) * 1e6, 'us')

    arm = pusher_kinematics('ur10')
    pushes = _pushes(rng, args.pushes)
    rejected = []

    def plan(push):
        try:
            plan_push(arm, PARKED, push[0], push[1], 0.05, 0.05)
        except MotionError as err:
            rejected.append(err.reason)

    plan(pushes[0])
    rejected.clear()
    seconds = _each(plan, pushes)
    emit('push_plan_median', np.median(seconds) * 1e3, 'ms')
    emit('push_plan_max', seconds.max() * 1e3, 'ms')
    emit('push_plan_rejected', len(rejected), 'count')


if __name__ == '__main__':
    main()
