"""Two FDEs on the same simulated pushes: which predicts the turn better, with a paired interval.

`bench_fde_shapes` measures one FDE; comparing two of its runs leaves the pushes' own spread in
the difference. Here both models predict the very same pushes (the simulator is deterministic
and the poses and pushes are drawn from one seed, whatever the model), and the difference of
their squared turn errors is compared push by push: the mean difference (deg^2) with its 95 %
paired-bootstrap interval (`evaluation.statistics.paired`), and each model's RMS turn error, per
library and per object. Use it to choose an FDE on the validation shapes:

    python -m push_planner.bench.compare_fde --models DIR --baseline models [--library validation]
"""
from __future__ import annotations

import argparse
import math

import numpy as np
import torch

from push_perception.cli import parse_strict
from push_planner.bench.bench_fde_shapes import PUSHES, push_errors, turn_errors_deg
from push_planner.evaluation.statistics import paired
from push_planner.models.fde import load_fde
from push_sim.objects import library_path, load_objects
from push_sim.world import PushWorld

POSES = 20


def squared_turn_errors(fde, specs, poses: int, pushes: int, seed: int, world) -> dict:
    """{object name: (M,) squared turn errors (deg^2)} of the pushes drawn from `seed`."""
    rng, out = np.random.default_rng(seed), {}
    for spec in specs:
        r = push_errors(fde, spec, poses, pushes, rng, world)
        out[spec.name] = turn_errors_deg(r) ** 2
    return out


def comparison_lines(models: dict, baseline: dict) -> list[str]:
    """Lines of the paired comparison of two {object: squared errors} on the same pushes."""
    def line(label, a, b):
        c = paired(a, b)
        return (f'{label:14s} RMS turn error {math.sqrt(a.mean()):5.2f} vs {math.sqrt(b.mean()):5.2f} deg; '
                f'squared error {c["diff"]:+7.1f} [{c["low"]:+.1f}, {c["high"]:+.1f}] deg^2 over {c["n"]} pushes')
    if [len(v) for v in models.values()] != [len(v) for v in baseline.values()]:
        raise ValueError('the two models were not given the same pushes')
    rows = [line(name, models[name], baseline[name]) for name in baseline]
    return rows + [line('all', np.concatenate(list(models.values())), np.concatenate(list(baseline.values())))]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--models', required=True, help='folder of the fde.pt to compare')
    parser.add_argument('--baseline', default='models', help='folder of the fde.pt to compare with')
    parser.add_argument('--library', default='validation', help='object library (default: validation)')
    parser.add_argument('--poses', type=int, default=POSES, help='poses per object')
    parser.add_argument('--pushes', type=int, default=PUSHES, help='pushes per pose')
    parser.add_argument('--seed', type=int, default=11)
    args = parse_strict(parser, argv)
    torch.set_num_threads(1)
    specs = load_objects(library_path(args.library))
    world = PushWorld('fast')
    try:
        errors = [squared_turn_errors(load_fde(f'{d}/fde.pt'), specs, args.poses, args.pushes, args.seed, world)
                  for d in (args.models, args.baseline)]
    finally:
        world.close()
    print(f'{args.models} (a) against {args.baseline} (b), {args.library} library, a - b:')
    print('\n'.join(comparison_lines(*errors)))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
