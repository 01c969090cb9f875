"""How often `orientation.symmetry_order` reads an object's symmetry right from one simulated mask.

For every object of the training, validation and symmetric libraries: POSES seeded off-centre
poses (`off_centre`, where the camera's parallax shows the walls), the order read from the
simulator's mask with and without the camera's parallax correction. Right: the YAML's symmetry (1 when it has none); a square read as order 2
counts as wrong. Prints bench lines: per object and reading, the fraction of poses read right
and the orders read.
`python -m push_planner.bench.bench_symmetry [--poses N]`
"""
from __future__ import annotations

import argparse
import collections
import json

import numpy as np

from push_perception.cli import parse_strict
from push_planner.bench.off_centre import library_poses
from push_planner.planning.orientation import CONTINUOUS, symmetry_order
from push_sim.objects import CONTINUOUS as YAML_CONTINUOUS

POSES = 40


def expected_order(spec) -> int:
    return CONTINUOUS if spec.symmetry == YAML_CONTINUOUS else int(spec.symmetry)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--poses', type=int, default=POSES)
    args = parse_strict(parser, argv)
    read: dict = {}
    for lib, spec, camera, state, _ in library_poses(args.poses):
        counts = read.setdefault((lib, spec.name), (spec, {'raw': collections.Counter(),
                                                            'corrected': collections.Counter()}))[1]
        counts['raw'][symmetry_order(state)] += 1
        counts['corrected'][symmetry_order(state, camera)] += 1
    right = {'raw': [], 'corrected': []}
    for (lib, name), (spec, counts_by_kind) in read.items():
        want = expected_order(spec)
        for kind, counts in counts_by_kind.items():
            right[kind].append(counts[want] / args.poses)
            print(json.dumps({'name': f'symmetry read right: {lib}/{name} (order {want}, '
                              f'0 = continuous), {kind}', 'value': right[kind][-1],
                              'unit': 'fraction of poses', 'orders_read': dict(sorted(counts.items()))}),
                  flush=True)
    for kind, values in right.items():
        print(json.dumps({'name': f'symmetry read right, mean over objects ({kind})',
                          'value': float(np.mean(values)), 'unit': 'fraction of poses'}))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
