"""make seeds: `make eval`'s `full` and `paper` on the novel library again with other trial seeds.

`make eval` reports one draw of 100 trials per object (seed 0). Its per-object figures, and most
of all the rotation effort, which averages the 10-25 trials that needed stage-2 pushes, move from
draw to draw. For each seed this runs `evaluate --objects novel --method full,paper`, 100 trials
per object, and out/seeds/summary.md gives per seed and object, and pooled over the seeds, `full`'s acc with its Wilson
interval, its stage-2 pushes as a share of `paper`'s on the same trials (paired bootstrap), both
efforts in the paper's reading with bootstrap intervals, and which of issue 11's targets that draw
misses; then the rotation effort read three ways (mean, median, mean without the largest trial)
with the share of it that the trials whose stage 1 reached its step limit carry. It reports on the
novel library, so nothing may be tuned on it.

`--variant NAME --set FIELD=VALUE ...` also runs `full` with those planner fields on every draw
(DIR/seed_S/NAME), and the summary pairs it with `full` on the same trials, per draw and pooled:
stage-2 pushes, pushes in all, the trials only one of them succeeded in, the trials that reached
stage 1's step limit. `--keep` reuses a draw's run already in --out (its results.json says the same
seed, trials and planner fields) instead of making it again: only for runs made by the same code.

    python scripts/seed_check.py [--seeds 0,1,2] [--trials 100] [--out out/seeds]
        [--variant NAME --set FIELD=VALUE ...] [--keep]
"""
from __future__ import annotations

import argparse
import json
import math
import pathlib
import subprocess
import sys

import numpy as np

from push_planner.evaluation import statistics
from push_planner.evaluation.journal import read_trials, trial_key
from push_planner.evaluation.results_table import interval, signed_interval
from push_planner.planning.presets import parse_overrides, preset_config

METHODS = ('full', 'paper')
READING = 'removed'                 # the paper's reading of the efforts (docs/RESULTS.md)
MIN_ACC, MIN_OBJECT_ACC = 0.99, 0.97
MAX_STAGE2_RATIO = 0.8              # full's mean stage-2 pushes against paper's, same trials
MAX_ROTATION_EFFORT, MAX_TRANSLATION_EFFORT = 1.1, 0.55


def same_trials(a: list[dict], b: list[dict]) -> list[tuple[dict, dict]]:
    """(a, b) pairs of records of the same trial, in a's order; a trial's own seed tells the draws
    apart (statistics.match_trials pairs one draw's records by object and trial index only)."""
    by_trial = {trial_key(t): t for t in b}
    return [(t, by_trial[trial_key(t)]) for t in a if trial_key(t) in by_trial]


def object_row(seed, name: str, full: list[dict], paper: list[dict]) -> tuple[str, list[str]]:
    """(table row, targets missed) of `full` on one object's trials (name 'all': every object)."""
    acc = statistics.wilson(sum(t['success'] for t in full), len(full))
    pairs = same_trials(full, paper)
    ratio = statistics.paired_ratio([a['stage2_steps'] for a, _ in pairs], [b['stage2_steps'] for _, b in pairs])
    rot = statistics.bootstrap_mean([t['efforts'][READING][0] for t in full])
    trans = statistics.bootstrap_mean([t['efforts'][READING][1] for t in full])
    missed = []
    if acc['rate'] < (MIN_ACC if name == 'all' else MIN_OBJECT_ACC):
        missed.append(f"acc < {MIN_ACC if name == 'all' else MIN_OBJECT_ACC}")
    if sum(a['stage2_steps'] for a, _ in pairs) > MAX_STAGE2_RATIO * sum(b['stage2_steps'] for _, b in pairs):
        missed.append(f'stage-2 pushes > {MAX_STAGE2_RATIO} x paper')
    if name != 'all':       # the effort targets hold per object, over the trials that have one
        if rot['n'] and rot['mean'] > MAX_ROTATION_EFFORT:
            missed.append(f'rotation effort > {MAX_ROTATION_EFFORT}')
        if trans['n'] and trans['mean'] > MAX_TRANSLATION_EFFORT:
            missed.append(f'translation effort > {MAX_TRANSLATION_EFFORT}')
    row = (f"| {seed} | {name} | {len(full)} | {interval(acc, 'rate')} | {interval(ratio, 'ratio')} | "
           f"{interval(rot)} ({rot['n']}) | {interval(trans)} ({trans['n']}) | "
           f"{', '.join(missed) or 'none'} |")
    return row, missed


def rotation_reading_row(seed, method: str, name: str, trials: list[dict], step_limit: int) -> str:
    """How far the rotation effort's mean rests on a few trials: median, mean without the largest
    trial, and the trials whose stage 1 reached its step limit (count, mean, share of the sum)."""
    cells = [(v, t['stage1_steps'] >= step_limit) for t in trials
             if (v := t['efforts'][READING][0]) is not None and math.isfinite(v)]
    if not cells:
        return f'| {seed} | `{method}` | {name} | 0 | - | - | - | - |'
    values = np.array([v for v, _ in cells])
    stalled = np.array([v for v, at_limit in cells if at_limit])
    rest = np.delete(values, values.argmax())
    limit = (f'{len(stalled)}: {stalled.mean():.2f}, {stalled.sum() / values.sum() * 100:.0f} %'
             if len(stalled) else '0')
    return (f"| {seed} | `{method}` | {name} | {len(values)} | {values.mean():.2f} | {np.median(values):.2f} | "
            f"{f'{rest.mean():.2f}' if len(rest) else '-'} ({values.max():.2f}) | {limit} |")


def rotation_reading_table(runs: dict, limits: dict) -> list[str]:
    """Lines of the rotation-effort reading table; runs: {method: [(seed, trials)]}, limits:
    {method: its stage-1 step limit}."""
    lines = ['', "## The rotation effort, read three ways", '',
             "The paper's reading is a mean over the trials that needed stage-2 pushes, and a trial with "
             "a small yaw error left at stage 2 counts many steps per 10 deg. Beside the mean: the median, "
             "the mean without the largest trial (in brackets), and the trials whose stage 1 reached its "
             "step limit: how many, their mean, their share of the sum.", '',
             '| seed | method | object | trials | mean | median | mean without the largest (largest) | '
             'stage-1 step limit: trials, mean, share of the sum |',
             '|---|---|---|---|---|---|---|---|']
    for method, draws in runs.items():
        for seed, trials in draws:
            for obj in dict.fromkeys(t['object'] for t in trials):
                lines.append(rotation_reading_row(seed, method, obj, [t for t in trials if t['object'] == obj],
                                                  limits[method]))
    return lines


def variant_row(seed, name: str, full: list[dict], variant: list[dict], step_limit: int) -> str:
    """Table row of the variant against `full` on their common trials of one object ('all': every object)."""
    pairs = same_trials(variant, full)
    s2 = statistics.paired([v['stage2_steps'] for v, _ in pairs], [f['stage2_steps'] for _, f in pairs])
    total = statistics.paired([v['stage1_steps'] + v['stage2_steps'] for v, _ in pairs],
                              [f['stage1_steps'] + f['stage2_steps'] for _, f in pairs])
    only_full = sum(f['success'] and not v['success'] for v, f in pairs)
    only_variant = sum(v['success'] and not f['success'] for v, f in pairs)
    limit_full = sum(f['stage1_steps'] >= step_limit for _, f in pairs)
    limit_variant = sum(v['stage1_steps'] >= step_limit for v, _ in pairs)
    rot = statistics.bootstrap_mean([v['efforts'][READING][0] for v, _ in pairs])
    return (f"| {seed} | {name} | {len(pairs)} | {signed_interval(s2)} | {signed_interval(total)} | "
            f"{only_full} / {only_variant} | {limit_full} / {limit_variant} | {interval(rot)} ({rot['n']}) |")


def variant_table(name: str, overrides: dict, step_limit: int, draws: list) -> list[str]:
    """Lines of the variant's paired table; draws: [(seed, full trials, variant trials)]; step_limit:
    the variant's stage-1 step limit."""
    fields = ', '.join(f'`{k}={json.dumps(v)}`' for k, v in overrides.items())
    lines = ['', f'## `{name}` ({fields}) against `full`', '',
             f'Paired on the same trials: mean difference `{name}` - `full` with a paired 95 % bootstrap '
             f'interval; the trials that only one of them succeeded in; the trials whose stage 1 reached its '
             f'step limit ({step_limit}); `{name}`\'s rotation effort as above.', '',
             f'| seed | object | paired trials | stage-2 pushes {name} - full | pushes in all {name} - full | '
             f'only full / only {name} succeeded | stage-1 step limit full / {name} | '
             f'{name} rotation effort (steps / 10 deg) |',
             '|---|---|---|---|---|---|---|---|']
    for seed, full, variant in draws:
        for obj in dict.fromkeys(t['object'] for t in full):
            lines.append(variant_row(seed, obj, [t for t in full if t['object'] == obj],
                                     [t for t in variant if t['object'] == obj], step_limit))
        lines.append(variant_row(seed, 'all', full, variant, step_limit))
    return lines


def with_pooled(draws: list) -> list:
    """draws [(seed, trials, trials, ...)] and, for more than one, ('pooled', each column joined)."""
    if len(draws) < 2:
        return draws
    columns = list(zip(*draws))[1:]
    return draws + [('pooled', *([t for trials in column for t in trials] for column in columns))]


def summary(results: dict, variant: tuple[str, dict] | None = None) -> str:
    """summary.md from {seed: {method: trials}}; variant: (name, planner fields) of a run held
    under its name in each draw's results."""
    lines = ['# `make eval` with other trial seeds', '',
             'Generated by `make seeds` (`scripts/seed_check.py`); do not edit by hand. `full` on the '
             'novel library, 100 trials per object per seed (seed 0: `make eval`\'s trials), then pooled; stage-2 pushes as mean(full) / mean(paper) '
             'on the same trials with a paired 95 % bootstrap interval; efforts in the paper\'s reading '
             f'(`{READING}`) with 95 % bootstrap intervals and, in brackets, the trials they average; '
             f'targets: acc >= {MIN_ACC} overall and >= {MIN_OBJECT_ACC} per object, stage-2 pushes '
             f'<= {MAX_STAGE2_RATIO} x paper, rotation effort <= {MAX_ROTATION_EFFORT} and translation '
             f'effort <= {MAX_TRANSLATION_EFFORT} per object.', '',
             '| seed | object | trials | acc [95 % Wilson] | stage-2 pushes full / paper | '
             'rotation effort (steps / 10 deg) | translation effort (steps / cm) | targets missed |',
             '|---|---|---|---|---|---|---|---|']
    methods = ['full', 'paper', *([variant[0]] if variant else [])]
    draws = with_pooled([(seed, *(runs[m] for m in methods)) for seed, runs in results.items()])
    for seed, full, paper, *_ in draws:
        for name in dict.fromkeys(t['object'] for t in full):
            lines.append(object_row(seed, name, [t for t in full if t['object'] == name],
                                    [t for t in paper if t['object'] == name])[0])
        lines.append(object_row(seed, 'all', full, paper)[0])
    readings = {'full': [(seed, full) for seed, full, *_ in draws]}
    limits = {'full': preset_config('full').stage1_max_steps}
    if variant is not None:
        name, overrides = variant
        readings[name] = [(seed, v) for seed, _, _, v in draws]
        limits[name] = preset_config('full', **overrides).stage1_max_steps
    lines += rotation_reading_table(readings, limits)
    if variant is not None:
        lines += variant_table(name, overrides, limits[name], [(seed, f, v) for seed, f, _, v in draws])
    return '\n'.join(lines) + '\n'


def finished(folder: pathlib.Path, seed: int, trials: int, overrides: dict) -> bool:
    """Whether `folder` holds a finished run of that seed, trials per object and planner fields."""
    path = folder / 'results.json'
    if not (path.exists() and (folder / 'trials.jsonl').exists()):
        return False
    r = json.loads(path.read_text())
    return (r.get('seed') == seed and r.get('trials_per_object') == trials
            and (r.get('planner_overrides') or {}) == overrides)


def evaluate(folder: pathlib.Path, seed: int, args, methods: list[str], overrides: list[str]) -> None:
    subprocess.run(['ros2', 'run', 'push_planner', 'evaluate', '--objects', 'novel',
                    '--trials', str(args.trials), '--seed', str(seed), '--workers', str(args.workers),
                    '--method', ','.join(methods), '--out', str(folder), '--quiet',
                    *[a for item in overrides for a in ('--set', item)]], check=True)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seeds', default='0,1,2', help="trial seeds, comma-separated (make eval's: 0)")
    parser.add_argument('--trials', type=int, default=100, help='trials per object')
    parser.add_argument('--workers', type=int, default=2)
    parser.add_argument('--out', default='out/seeds')
    parser.add_argument('--variant', help='also run `full` with the --set fields under this name, paired with it')
    parser.add_argument('--set', action='append', default=[], metavar='FIELD=VALUE',
                        help="a planner field of the variant (repeatable; evaluate's --set)")
    parser.add_argument('--keep', action='store_true',
                        help='reuse the finished runs in --out with the same seed, trials and fields')
    args = parser.parse_args(argv)
    if bool(args.variant) != bool(args.set) or (args.variant or '') in (*METHODS, 'summary.md'):
        parser.error('--variant NAME (not full or paper) and at least one --set go together')
    try:
        overrides = parse_overrides(args.set)
    except ValueError as e:
        parser.error(str(e))
    out = pathlib.Path(args.out)
    results = {}
    for seed in (int(s) for s in args.seeds.split(',')):
        folder = out / f'seed_{seed}'
        todo = [m for m in METHODS if not (args.keep and finished(folder / m, seed, args.trials, {}))]
        if todo:
            evaluate(folder if len(todo) > 1 else folder / todo[0], seed, args, todo, [])
        results[seed] = {m: read_trials(folder / m) for m in METHODS}
        if args.variant:
            target = folder / args.variant
            if not (args.keep and finished(target, seed, args.trials, overrides)):
                evaluate(target, seed, args, ['full'], args.set)
            results[seed][args.variant] = read_trials(target)
    out.mkdir(parents=True, exist_ok=True)
    (out / 'summary.md').write_text(summary(results, (args.variant, overrides) if args.variant else None))
    print(f'wrote {out / "summary.md"}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
