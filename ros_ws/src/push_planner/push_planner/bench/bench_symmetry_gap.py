"""The overlap gap that the yaw tracker's symmetry evidence weighs, on truly symmetric objects.

For every object of the training and validation libraries whose YAML gives an order k >= 2:
PAIRS seeded pairs of off-centre poses (centroid uniform in |x|, |y| <= off_centre.LIMIT, yaw
uniform), the second pose's mask registered against the first's at their true relative yaw and at
each symmetric turn j 360/k deg from it (`register_near`, within the tracker's
SYMMETRY_WINDOW_DEG). The gap is the overlap at the true yaw minus that at the turn; per object
and turn it prints the mean and the spread (population std) over the pairs. For a truly symmetric
shape it is noise about zero: `orientation.SYMMETRY_GAP_STD` is that noise's scale.
`python -m push_planner.bench.bench_symmetry_gap [--pairs N]`
"""
from __future__ import annotations

import argparse
import math

import numpy as np

from push_perception.cli import parse_strict
from push_perception.geometry import CameraModel, register_near
from push_planner.bench.emit import emit
from push_planner.bench.off_centre import LIMIT
from push_planner.planning.orientation import SYMMETRY_WINDOW_DEG
from push_sim.objects import library_path, load_objects
from push_sim.world import PushWorld

LIBRARIES = ('train', 'validation')
PAIRS = 24


def pose_mask(world, spec, rng) -> tuple[float, np.ndarray]:
    """(yaw, mask) of the object at a seeded off-centre pose."""
    yaw = rng.uniform(-math.pi, math.pi)
    world.reset(spec, (*rng.uniform(-LIMIT, LIMIT, 2), yaw))
    return yaw, world.render_mask()


def gaps(world, spec, order: int, pairs: int, rng) -> np.ndarray:
    """(pairs, order - 1) overlap gaps at the symmetric turns j = 1 .. order-1."""
    camera = CameraModel.from_dict(world.camera_info())
    out = []
    for _ in range(pairs):
        (yaw_a, a), (yaw_b, b) = pose_mask(world, spec, rng), pose_mask(world, spec, rng)
        true = yaw_b - yaw_a
        tracked = register_near(a, b, camera, true, SYMMETRY_WINDOW_DEG)[1]
        out.append([tracked - register_near(a, b, camera, true + 2 * math.pi * j / order,
                                            SYMMETRY_WINDOW_DEG)[1] for j in range(1, order)])
    return np.asarray(out)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--pairs', type=int, default=PAIRS)
    args = parse_strict(parser, argv)
    world, rng = PushWorld('fast'), np.random.default_rng(0)
    try:
        for lib in LIBRARIES:
            for spec in load_objects(library_path(lib)):
                if not isinstance(spec.symmetry, int) or spec.symmetry < 2:
                    continue
                g = gaps(world, spec, spec.symmetry, args.pairs, rng)
                for j in range(1, spec.symmetry):
                    turn = f'{lib}/{spec.name}, turn {360 * j // spec.symmetry} deg'
                    emit(f'symmetry gap mean: {turn}', g[:, j - 1].mean(), 'IoU', digits=4)
                    emit(f'symmetry gap spread: {turn}', g[:, j - 1].std(), 'IoU', digits=4)
    finally:
        world.close()
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
