"""How far the FDE's prediction of stage 1's lines lies from the simulator's, with the true PCOM
and with a PCOM as far off as the planner's.

Stage 1 picks one of its lines (`two_stage.stage1_lines`: beside the PCOM, toward the goal and
on the side directions) by the FDE's predicted change; given the true change of every line
(`evaluate --method oracle-stage1`) it takes about 2 pushes fewer per trial (docs/ARCHITECTURE.md).
This bench splits that error: per object of each library, POSES seeded poses, a goal GOAL_DISTANCE
away in a seeded direction, `full`'s stage-1 lines aimed through the true PCOM, each pushed from
the same state in the simulator, and the FDE's prediction given (a) the true PCOM and (b) a PCOM
`--pcom-error` away from it in a seeded direction (default 12 mm, about the error of the PCOM the
planner plans with, `pcom_error_mm` in trials.jsonl); each library's draws are seeded from --seed
and its name, so its figures do not depend on the other libraries listed. Prints bench lines per library: the turn's
RMS error (deg) and the RMS error of the progress toward the goal (mm) for (a) and (b), and the
RMS turn itself (the error of predicting no turn).

    python -m push_planner.bench.bench_stage1_lines [--libraries train,validation] [--poses 10]
"""
from __future__ import annotations

import argparse
import functools
import math
import zlib

import numpy as np

from push_perception.geometry import CameraModel, mask_state
from push_planner.bench.bench_fde_shapes import fde_and_world
from push_planner.bench.emit import emit
from push_planner.evaluation.oracle_model import simulated_changes
from push_planner.planning.limits import start_clearance
from push_planner.planning.presets import preset_config
from push_planner.planning.stage2 import predict_changes
from push_planner.planning.two_stage import stage1_lines
from push_sim.objects import library_path, load_objects

POSES, GOAL_DISTANCE, POSE_LIMIT, PCOM_ERROR = 10, 0.15, 0.10, 0.012

_emit = functools.partial(emit, digits=3)


def rms(x: np.ndarray) -> float:
    return math.sqrt(np.mean(x ** 2))


def line_errors(fde, spec, poses: int, pcom_error: float, rng: np.random.Generator, world) -> np.ndarray:
    """(M, 5) per stage-1 line of `spec`: true turn, turn error with the true PCOM and with the one
    pcom_error off, progress error (m) with each."""
    cfg, rows = preset_config('full'), []
    for _ in range(poses):
        world.reset(spec, (*rng.uniform(-POSE_LIMIT, POSE_LIMIT, 2), rng.uniform(-np.pi, np.pi)), rng=rng)
        camera = CameraModel.from_dict(world.camera_info())
        mask = world.render_mask()
        state = mask_state(mask, camera)
        toward = rng.uniform(-np.pi, np.pi)
        u = np.array([math.cos(toward), math.sin(toward)])
        pcom = world.true_pcom()
        off = rng.uniform(-np.pi, np.pi)
        wrong = pcom + pcom_error * np.array([math.cos(off), math.sin(off)])
        lines = stage1_lines(state, state.vcom + GOAL_DISTANCE * u, pcom, cfg, cfg.push_forward,
                             start_clearance(camera))
        if lines is None:
            continue
        _, starts, ends, c, eligible = lines
        starts, ends, contacts, normals = starts[eligible], ends[eligible], c.point[eligible], c.normal[eligible]
        true = simulated_changes(world, starts, ends)
        ok = np.all(np.isfinite(true), axis=1)
        predicted = [predict_changes(fde, ends, contacts, normals, state.vcom, p, state.area)
                     for p in (pcom, wrong)]
        rows.append(np.column_stack([true[:, 2]] + [p[:, 2] - true[:, 2] for p in predicted]
                                    + [(p[:, :2] - true[:, :2]) @ u for p in predicted])[ok])
    return np.concatenate(rows) if rows else np.zeros((0, 5))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--libraries', default='train,validation', help='comma-separated object libraries')
    parser.add_argument('--poses', type=int, default=POSES, help='poses per object')
    parser.add_argument('--pcom-error', type=float, default=PCOM_ERROR, help='PCOM error of (b) (m)')
    args, fde, _, world = fde_and_world(parser, argv)
    mm = round(args.pcom_error * 1000)
    try:
        for lib in args.libraries.split(','):
            rng = np.random.default_rng([args.seed, zlib.crc32(lib.encode())])   # whatever else is listed
            r = np.concatenate([line_errors(fde, spec, args.poses, args.pcom_error, rng, world)
                                for spec in load_objects(library_path(lib))])
            _emit(f'stage1_observed_turn_rms_{lib}', math.degrees(rms(r[:, 0])), 'deg')
            _emit(f'stage1_fde_turn_rms_error_{lib}/true_pcom', math.degrees(rms(r[:, 1])), 'deg')
            _emit(f'stage1_fde_turn_rms_error_{lib}/pcom_{mm}mm_off', math.degrees(rms(r[:, 2])), 'deg')
            _emit(f'stage1_fde_progress_rms_error_{lib}/true_pcom', 1000 * rms(r[:, 3]), 'mm')
            _emit(f'stage1_fde_progress_rms_error_{lib}/pcom_{mm}mm_off', 1000 * rms(r[:, 4]), 'mm')
            _emit(f'stage1_lines_{lib}', len(r), 'count')
    finally:
        world.close()
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
