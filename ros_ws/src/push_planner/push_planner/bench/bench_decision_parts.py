"""Where the time of a stage-2 decision goes inside an evaluation run, one JSON line per number.

`bench_decision_parts [--trials 5] [--objects novel]`: fast-path trials (evaluate.run_fast, one
worker in this process, torch 1 thread, trained models when present) of the methods `paper` and
`full`, with timers around the parts of `TwoStagePlanner.decide`; medians over the stage-2
decisions of: the whole decide(), the goal errors (`relative_pose`, paper) or the yaw tracking
(`YawTracker.update`, full), the PCOM fit's update and estimate (full), the sub-goal mask, and
the choice (`choose_push`, paper; CAP candidates and the look-ahead search, full). bench_planner
times the choice alone, on one mask with untrained models; for comparison, the same choice with
these models on that mask.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import pathlib
import tempfile
import time
from collections import defaultdict

import numpy as np
import torch

from push_perception.cli import parse_strict
from push_planner.bench.bench_eval import _untrained_models
from push_planner.evaluation.evaluate import models_trained, run_fast
from push_planner.models.weights import models_dir
from push_planner.evaluation.trials import make_trials
from push_planner.planning import orientation, pcom_fit, two_stage
from push_sim.objects import library_path, load_objects

PARTS = {'goal_errors': (two_stage, 'goal_errors'), 'yaw_tracking': (orientation.YawTracker, 'update'),
         'subgoal': (two_stage, 'make_subgoal'), 'choose_push': (two_stage, 'choose_push'),
         'candidates': (two_stage, 'candidate_pushes'), 'search': (two_stage, 'search'),
         'pcom_fit_add': (pcom_fit.PcomFit, 'add'), 'pcom_fit_estimate': (pcom_fit.PcomFit, 'estimate'),
         'decide': (two_stage.TwoStagePlanner, 'decide')}


@contextlib.contextmanager
def timed_parts(times: defaultdict):
    """Wraps every PARTS function so that each call inside a decide() that returns a push appends
    its seconds to times[(stage of that push, part)]."""
    calls: list | None = None
    originals = {part: getattr(owner, name) for part, (owner, name) in PARTS.items()}

    def wrap(part, fn):
        def timed(*args, **kwargs):
            nonlocal calls
            if part == 'decide':
                calls = []
            t0 = time.perf_counter()
            out = fn(*args, **kwargs)
            if calls is not None:
                calls.append((part, time.perf_counter() - t0))
            if part == 'decide':
                if not out.done:
                    for name, seconds in calls:
                        times[(out.stage, name)].append(seconds)
                calls = None
            return out
        return timed
    try:
        for part, (owner, name) in PARTS.items():
            setattr(owner, name, wrap(part, originals[part]))
        yield
    finally:
        for part, (owner, name) in PARTS.items():
            setattr(owner, name, originals[part])


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--trials', type=int, default=5, help='trials per object and method')
    parser.add_argument('--objects', default='novel', help='push_sim object library')
    parser.add_argument('--candidates', type=int, default=500)
    args = parse_strict(parser, argv)
    torch.set_num_threads(1)
    specs = load_objects(library_path(args.objects))
    trials = make_trials(specs, args.trials, 0)
    with tempfile.TemporaryDirectory(prefix='bench_parts_') as tmp:
        folder = models_dir() if models_trained(models_dir()) else _untrained_models(pathlib.Path(tmp))
        for method in ('paper', 'full'):
            times = defaultdict(list)
            with timed_parts(times):
                run_fast(method, trials, specs, folder, args.candidates, 0, 48, 1, progress=False)
            for part in PARTS:
                t = times.get((two_stage.STAGE_ORIENT, part))
                if t:
                    print(json.dumps({'name': f'eval_stage2_{part}_{method}_median', 'unit': 'ms',
                                      'value': round(1000 * float(np.median(t)), 3), 'calls': len(t)}),
                          flush=True)
        print(json.dumps({'name': 'bench_scene_choose_push_paper_median', 'unit': 'ms',
                          'value': round(_bench_scene_choice(folder, args.candidates, 30), 3)}), flush=True)


def _bench_scene_choice(folder: pathlib.Path, n: int, repeats: int) -> float:
    """Median ms of bench_planner's paper decision (its L-block mask) with the models in folder."""
    from push_perception.geometry import mask_state
    from push_planner.bench.bench_planner import _median_ms, _scene
    from push_planner.evaluation.methods import Models
    from push_planner.planning.goal import Goal, goal_errors, goal_mask
    from push_planner.planning.limits import start_clearance
    from push_planner.planning.stage2 import choose_push
    from push_planner.planning.subgoal import make_subgoal
    models = Models.load(folder)
    camera, mask, *_ = _scene()
    state = mask_state(mask, camera)
    goal = Goal(0.1, 0.05, 0.6)
    err = goal_errors(mask, state, goal_mask(mask, state, camera, goal), goal, camera)
    sub = make_subgoal(mask, camera, err.dx, err.dy, err.dyaw)
    gen, clearance = torch.Generator().manual_seed(0), start_clearance(camera)
    return _median_ms(lambda: choose_push(models.cap, models.fde, camera, mask, state, sub.mask, sub.change,
                                          state.vcom, n, 'cap', generator=gen, clearance=clearance), repeats)


if __name__ == '__main__':
    main()
