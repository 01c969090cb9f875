"""Timing of the evaluator, one JSON line {"name", "value", "unit"} per number.

`bench_eval [--trials 1] [--workers 2]`: wall time of one fast-path trial per method (mean over
the first `--trials` trials of every novel object; trained models from models/ when present,
else untrained ones, named in each line), and the projected wall time of `make eval`
(4 objects x 100 trials x every method) with `--workers` processes: per-trial time x trials /
workers (the trials are independent; with 2 cores, 2 workers is the most that helps); and the
throughput of method `full` on `--workers` local processes and on a local Ray instance with as many
CPUs (trials per second over `--throughput-trials` per object, start-up of the pool or of Ray
included), on the same trials.
"""
from __future__ import annotations

import argparse
import functools
import pathlib
import tempfile
import time

import torch

from push_perception.cli import parse_strict
from push_planner.evaluation.evaluate import models_trained, run_fast
from push_planner.evaluation.methods import METHODS
from push_planner.models.weights import models_dir
from push_planner.evaluation.trials import make_trials
from push_sim.objects import library_path, load_objects
from push_planner.bench.emit import emit

EVAL_TRIALS = 100


_emit = functools.partial(emit, digits=3)


def _untrained_models(folder: pathlib.Path) -> pathlib.Path:
    from push_planner.models.cap import CAP
    from push_planner.models.fde import FDE
    from push_planner.models.ppe import PPE
    from push_planner.models.weights import save_model
    torch.manual_seed(0)
    for name, model in (('cap', CAP()), ('fde', FDE()), ('ppe', PPE())):
        save_model(model, folder / f'{name}.pt', {}, {'note': 'untrained, for bench_eval'}, {})
    return folder


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--trials', type=int, default=1, help='trials per object and method timed')
    parser.add_argument('--workers', type=int, default=2, help='workers of the projected make eval')
    parser.add_argument('--candidates', type=int, default=500)
    parser.add_argument('--throughput-trials', type=int, default=5,
                        help='trials per object of the local-vs-Ray throughput run')
    args = parse_strict(parser, argv)
    torch.set_num_threads(1)
    with tempfile.TemporaryDirectory(prefix='bench_eval_') as tmp:
        folder = models_dir() if models_trained(models_dir()) else _untrained_models(pathlib.Path(tmp))
        kind = 'trained' if models_trained(folder) else 'untrained'
        specs = load_objects(library_path('novel'))
        trials = make_trials(specs, args.trials, 0)
        total = 0.0
        for method in METHODS:
            t0 = time.perf_counter()
            run_fast(method, trials, specs, folder, args.candidates, 0, None, 1, progress=False)
            per_trial = (time.perf_counter() - t0) / len(trials)
            _emit(f'eval_trial_wall_{method}_{kind}_models', per_trial, 's')
            total += per_trial * len(specs) * EVAL_TRIALS
        _emit(f'make_eval_projected_wall_{len(specs)}x{EVAL_TRIALS}x{len(METHODS)}_workers{args.workers}'
              f'_{kind}_models', total / args.workers / 3600, 'h')
        many = make_trials(specs, args.throughput_trials, 0)
        for backend in ('local', 'ray'):
            t0 = time.perf_counter()
            run_fast('full', many, specs, folder, args.candidates, 0, None, args.workers,
                     progress=False, backend=backend)
            _emit(f'eval_trials_per_second_full_{backend}_{args.workers}_workers_{kind}_models',
                  len(many) / (time.perf_counter() - t0), 'trials/s')


if __name__ == '__main__':
    main()
