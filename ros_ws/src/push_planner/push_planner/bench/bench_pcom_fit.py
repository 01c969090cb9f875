"""How well the PCOM fit's reported spread covers its error, on the validation shapes.

`full` runs TRIALS seeded trials per validation shape (`evaluate --objects validation --seed 3`'s
first ones) in process; at every decision after the first push, the PCOM the planner planned with
is compared with the simulator's true PCOM. The fit's reported spread (`Decision.pcom_std`, the
radius of the one-sigma disc on /push/markers) is calibrated when the RMS error equals the RMS
spread (their ratio 1) and about 63 % of the errors fall inside the disc (an isotropic 2-D
Gaussian: P(|e| < sqrt(sx^2 + sy^2)) = 1 - exp(-1)). It prints both, and the ratio for the
posterior's own spread (`pcom_fit.FitConfig.spread_scale` times smaller), which that scale is
chosen from.
`python -m push_planner.bench.bench_pcom_fit [--trials N]`
"""
from __future__ import annotations

import argparse

import numpy as np
import torch

from push_perception.cli import parse_strict
from push_planner.bench.emit import emit
from push_planner.evaluation.methods import METHODS, Models, fast_episode
from push_planner.evaluation.trials import make_trials
from push_planner.models.weights import models_dir
from push_planner.planning.pcom_fit import FitConfig
from push_sim.objects import library_path, load_objects
from push_sim.world import PushWorld

TRIALS = 4
SEED = 3


def errors_and_spreads(world, models: Models, trials, specs) -> tuple[np.ndarray, np.ndarray]:
    """(|planned - true PCOM|, reported spread) in m at every decision that has a spread."""
    errors, spreads = [], []
    for trial in trials:
        log = fast_episode(world, models, METHODS['full'], trial, specs[trial.object_name],
                           planner_seed=SEED)[0]
        for step in log.steps:
            if np.isfinite(step.pcom_std):
                errors.append(float(np.linalg.norm(step.planned_pcom - step.true_pcom)))
                spreads.append(step.pcom_std)
    return np.asarray(errors), np.asarray(spreads)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--trials', type=int, default=TRIALS, help='trials per validation shape')
    parser.add_argument('--models-dir', default=None,
                        help='cap.pt, fde.pt, ppe.pt (default: $PUSH_MODELS_DIR or the repo\'s models/)')
    args = parse_strict(parser, argv)
    torch.set_num_threads(1)
    models = Models.load(args.models_dir or models_dir())
    specs = load_objects(library_path('validation'))
    world = PushWorld('fast')
    try:
        errors, spreads = errors_and_spreads(world, models, make_trials(specs, args.trials, SEED),
                                             {s.name: s for s in specs})
    finally:
        world.close()
    rms_error, rms_spread = np.sqrt(np.mean(errors ** 2)), np.sqrt(np.mean(spreads ** 2))
    emit('pcom fit: decisions with a spread', len(errors), 'decisions', digits=0)
    emit('pcom fit: RMS error', rms_error * 1000, 'mm')
    emit('pcom fit: RMS reported spread', rms_spread * 1000, 'mm')
    emit('pcom fit: RMS error / RMS reported spread', rms_error / rms_spread, 'ratio')
    emit('pcom fit: RMS error / RMS posterior spread', rms_error / rms_spread * FitConfig.spread_scale, 'ratio')
    emit('pcom fit: errors inside the one-sigma disc', float(np.mean(errors <= spreads)), 'fraction')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
