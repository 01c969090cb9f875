"""How often `orientation.symmetry_order` reads an object's symmetry right from one simulated mask.

For every object of the training, validation and symmetric libraries: POSES seeded poses with
the centroid uniform in |x|, |y| <= 0.21 m (off-centre, where the camera's parallax shows the
walls), the mask rendered by the simulator, the order read with and without the camera's
parallax correction. Right: the YAML's symmetry (1 when it has none); a square read as order 2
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
from push_perception.geometry import CameraModel, mask_state
from push_planner.planning.orientation import CONTINUOUS, symmetry_order
from push_sim.objects import CONTINUOUS as YAML_CONTINUOUS
from push_sim.objects import library_path, load_objects
from push_sim.world import PushWorld

LIBRARIES = ('train', 'validation', 'symmetric')
POSES = 40
LIMIT = 0.21


def expected_order(spec) -> int:
    return CONTINUOUS if spec.symmetry == YAML_CONTINUOUS else int(spec.symmetry)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--poses', type=int, default=POSES)
    args = parse_strict(parser, argv)
    world = PushWorld('fast')
    rng = np.random.default_rng(0)
    right = {'raw': [], 'corrected': []}
    for lib in LIBRARIES:
        for spec in load_objects(library_path(lib)):
            read = {'raw': collections.Counter(), 'corrected': collections.Counter()}
            for _ in range(args.poses):
                world.reset(spec, (*rng.uniform(-LIMIT, LIMIT, 2), rng.uniform(-np.pi, np.pi)))
                camera = CameraModel.from_dict(world.camera_info())
                state = mask_state(world.render_mask(), camera)
                read['raw'][symmetry_order(state)] += 1
                read['corrected'][symmetry_order(state, camera)] += 1
            want = expected_order(spec)
            for kind, counts in read.items():
                right[kind].append(counts[want] / args.poses)
                print(json.dumps({'name': f'symmetry read right: {lib}/{spec.name} (order {want}, '
                                  f'0 = continuous), {kind}', 'value': right[kind][-1],
                                  'unit': 'fraction of poses', 'orders_read': dict(sorted(counts.items()))}),
                      flush=True)
    for kind, values in right.items():
        print(json.dumps({'name': f'symmetry read right, mean over objects ({kind})',
                          'value': float(np.mean(values)), 'unit': 'fraction of poses'}))
    world.close()
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
