"""How much of the FDE's error on a shape could the shape's own pushes teach it?

The planner adapts to the object at hand within an episode (the push memory, the PCOM fit). This
bench measures what adapting the FDE's weights to one object could gain, with more data than an
episode has: per object of a library, the pushes of `bench_fde_shapes.made_pushes` (uniform
pushes from seeded poses, the true PCOM) are split by pose, the first half of the poses to adapt
on (`poses / 2 * pushes`, 80 by default; an episode makes 10 to 30 pushes) and the second half to
test on, and a copy of the FDE is fine-tuned on the first half (full batch, Adam, its own loss).
Prints bench lines per object and for the library: the turn's RMS error (deg) on the test half
and on the adaptation half after each number of steps in `--steps` (0: the FDE as shipped). The
step count that is best on the test half is chosen with hindsight, so its error is optimistic.

    python -m push_planner.bench.bench_fde_adaptation [--library validation] [--steps 10,30,100,300]
"""
from __future__ import annotations

import argparse
import copy
import functools
import math

import numpy as np
import torch

from push_perception.cli import parse_strict
from push_perception.geometry import fde_features
from push_planner.bench.bench_fde_shapes import made_pushes, turn_errors_deg
from push_planner.bench.emit import emit
from push_planner.models.fde import load_fde
from push_sim.objects import library_path, load_objects
from push_sim.world import PushWorld

POSES, PUSHES, STEPS, LR = 20, 8, '10,30,100,300', 3e-4

_emit = functools.partial(emit, digits=3)


def pose_samples(spec, poses: int, pushes: int, rng: np.random.Generator, world) -> list:
    """Per pose with pushes made: (features (K, 11) with the true PCOM, observed (K, 3))."""
    return [(fde_features(*made, state.vcom, pcom, state.area), observed)
            for _, _, state, pcom, made, observed in made_pushes(spec, poses, pushes, rng, world)
            if len(observed)]


def model_turn_errors(fde, features: np.ndarray, observed: np.ndarray) -> np.ndarray:
    """(K,) predicted minus observed turn (deg) of `fde` on the pushes."""
    with torch.no_grad():
        predicted = fde(torch.from_numpy(features)).double().numpy()
    return turn_errors_deg(np.hstack([predicted, observed]))


def adapted(fde, features: np.ndarray, observed: np.ndarray, checkpoints, lr: float):
    """Copies of `fde` fine-tuned on the pushes (full batch, Adam), one per number of steps in
    `checkpoints` (ascending), in eval mode: {steps: model}."""
    model = copy.deepcopy(fde).train()
    opt = torch.optim.Adam(model.parameters(), lr=lr)
    x, y = torch.from_numpy(features), torch.from_numpy(observed.astype(np.float32))
    out, done = {}, 0
    for steps in checkpoints:
        for _ in range(steps - done):
            opt.zero_grad()
            model.loss(x, y).backward()
            opt.step()
        done = steps
        out[steps] = copy.deepcopy(model).eval()
    return out


def object_errors(fde, samples: list, checkpoints, lr: float) -> dict:
    """Turn errors (deg) of one object's pose samples: {steps: errors} on the test half (the later
    poses) after adapting on the first half for that many steps (0: the FDE as it is), and on the
    first half itself ('fit')."""
    half = len(samples) // 2
    fit, test = ([np.concatenate([s[i] for s in part]) for i in (0, 1)]
                 for part in (samples[:half], samples[half:]))
    models = adapted(fde, *fit, checkpoints, lr)
    return {'test': {0: model_turn_errors(fde, *test), **{k: model_turn_errors(m, *test) for k, m in models.items()}},
            'fit': {0: model_turn_errors(fde, *fit), **{k: model_turn_errors(m, *fit) for k, m in models.items()}}}


def rms(x: np.ndarray) -> float:
    """Root mean square."""
    return math.sqrt(float(np.mean(np.square(x))))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--library', default='validation', help='object library (default: validation)')
    parser.add_argument('--models', default='models', help='folder of fde.pt')
    parser.add_argument('--poses', type=int, default=POSES, help='poses per object (half adapt, half test)')
    parser.add_argument('--pushes', type=int, default=PUSHES, help='pushes per pose')
    parser.add_argument('--steps', default=STEPS, help='fine-tuning steps to report, comma-separated')
    parser.add_argument('--lr', type=float, default=LR, help='fine-tuning learning rate')
    parser.add_argument('--seed', type=int, default=11)
    args = parse_strict(parser, argv)
    if args.poses < 2:
        parser.error('--poses must be at least 2: half to adapt on, half to test on')
    try:
        checkpoints = sorted({int(k) for k in str(args.steps).split(',')})
    except ValueError:
        parser.error(f'--steps must be comma-separated integers, got {args.steps!r}')
    if checkpoints[0] < 1:
        parser.error('--steps must be positive')
    torch.set_num_threads(1)
    torch.manual_seed(args.seed)
    fde = load_fde(f'{args.models}/fde.pt')
    rng, world = np.random.default_rng(args.seed), PushWorld('fast')
    pooled = {part: {k: [] for k in [0, *checkpoints]} for part in ('test', 'fit')}
    try:
        for spec in load_objects(library_path(args.library)):
            samples = pose_samples(spec, args.poses, args.pushes, rng, world)
            if len(samples) < 2:
                raise SystemExit(f'{spec.name}: pushes from fewer than 2 poses, nothing to split')
            r = object_errors(fde, samples, checkpoints, args.lr)
            for part in pooled:
                for k, errs in r[part].items():
                    _emit(f'fde_turn_rms_error_{part}_after_{k}_steps/{spec.name}', rms(errs), 'deg')
                    pooled[part][k].append(errs)
    finally:
        world.close()
    for part in pooled:
        for k, errs in pooled[part].items():
            _emit(f'fde_turn_rms_error_{part}_after_{k}_steps', rms(np.concatenate(errs)), 'deg')
    _emit('fde_adaptation_pushes_per_object', args.poses // 2 * args.pushes, 'count')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
