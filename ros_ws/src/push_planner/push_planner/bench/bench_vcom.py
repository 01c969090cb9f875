"""How far the mask's VCOM lies from the footprint's true centroid: what the stop margin must cover.

The planner judges the goal region on the VCOM of the current mask (`geometry.mask_state`), the
evaluator on the simulator's centroid; the planner's `stop_margin` keeps it inside by more than
their difference. Over POSES off-centre poses of every library object (`off_centre`, where the
camera's parallax is largest), the distance between the two. Prints bench lines: mean, 95th
percentile and largest distance (mm) over all poses, and the planner's default stop margin.
`python -m push_planner.bench.bench_vcom [--poses N]`
"""
from __future__ import annotations

import argparse

import numpy as np

from push_perception.cli import parse_strict
from push_planner.bench.emit import emit
from push_planner.bench.off_centre import library_poses
from push_planner.planning.two_stage import PlannerConfig

POSES = 20


def vcom_errors(poses: int, seed: int = 0) -> np.ndarray:
    """(objects x poses,) |VCOM - centroid| (m) over the libraries' objects."""
    return np.asarray([np.hypot(*(state.vcom - centroid))
                       for _, _, _, state, centroid in library_poses(poses, seed)])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--poses', type=int, default=POSES, help='poses per object')
    args = parse_strict(parser, argv)
    mm = 1000 * vcom_errors(args.poses)
    for name, value in (('vcom_error_mean_mm', mm.mean()), ('vcom_error_p95_mm', np.percentile(mm, 95)),
                        ('vcom_error_max_mm', mm.max()),
                        ('planner_stop_margin_mm', 1000 * PlannerConfig().stop_margin)):
        emit(name, value, 'mm', digits=3)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
