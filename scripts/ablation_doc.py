"""Generates docs/ABLATIONS.md from the variants `make ablations` ran (out/ablations/*/trials.jsonl).

Every variant is paired with `full` on the same validation trials (object and trial index), the
named ones in the order below, then any other folder (an ad hoc variant) by name:
acc with its Wilson interval, the paired differences in success, stage-2 pushes and all pushes
with their paired-bootstrap intervals, the paired difference in the yaw error left when stage 2
began (what stage 1 turned), and the verdict of evaluation.statistics.
`python scripts/ablation_doc.py [--dir out/ablations] [--out docs/ABLATIONS.md]`
"""
from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / 'ros_ws' / 'src' / 'push_planner'))
from push_planner.evaluation import metrics, statistics  # noqa: E402
from push_planner.evaluation.results_table import fmt  # noqa: E402

REFERENCE = 'full'
ORDER = ('paper', 'neither', 'no-uniform-roots', 'no-push-memory', 'no-pcom-fit', 'memory-angle-20', 'uniform-roots-200',
         'wider-search', 'depth-4', 'stage1-turn-choice', 'stage1-grazing-lines', 'stage1-2-lines',
         'stage1-6-lines', 'stage1-no-side-directions', 'stage1-side-30', 'stage1-side-15x4', 'stage1-lookahead', 'stage1-no-lookahead-after',
         'stage1-no-yaw-distance', 'stage1-yaw-distance-7cm', 'stage1-yaw-distance-15cm', 'stage1-handover-5cm', 'stage1-handover-12cm', 'stop-margin-1cm', 'stop-margin-3deg', 'stop-margin-4deg',
         'target-2cm', 'target-3.2cm', 'target-4deg', 'target-7deg', 'cost-rotation-6deg', 'cost-rotation-11deg',
         'paper-fde', 'oracle-stage1')
HEADER = ('| variant | planner fields changed | acc [95 % Wilson] | paired trials | success a - full '
          '| only a / only full succeeded | stage-2 pushes a - full | all pushes a - full '
          '| yaw error at stage 2 (deg) a - full | verdict: success | verdict: stage-2 pushes |\n'
          '|---|---|---|---|---|---|---|---|---|---|---|')


def signed(est: dict) -> str:
    """'+d [+low, +high]' of a paired difference."""
    return f"{est['diff']:+.2f} [{est['low']:+.2f}, {est['high']:+.2f}]"


def load(folder: pathlib.Path) -> tuple[dict, dict]:
    """({(object, trial): row}, results.json) of one variant."""
    rows = {(r['object'], r['trial']): r
            for r in map(json.loads, (folder / 'trials.jsonl').read_text().splitlines())}
    return rows, json.loads((folder / 'results.json').read_text())


def handover_yaw_deg(r: dict) -> float:
    """The true yaw error (deg, modulo the symmetry) when stage 2 began; at the end of an episode
    that never reached stage 2."""
    pose = next((s['before'] for s in r['steps'] if s['stage'] == 2), r['final'])
    return math.degrees(metrics.pose_errors(pose, r['target'], r['symmetry'])[1])


def changed(results: dict, reference: dict) -> str:
    """What the variant changed against `full`: its method, its planner fields, its weights."""
    if results['method'] != REFERENCE:
        return f"method `{results['method']}`"
    parts = [f'`{k}={json.dumps(v)}`' for k, v in (results.get('planner_overrides') or {}).items()]
    if results.get('models_dir') != reference.get('models_dir'):
        parts.append(f"weights `{results['models_dir']}`")
    return ', '.join(parts) or '-'


def row(name: str, variant: tuple, reference: dict, ref_results: dict) -> str:
    rows, results = variant
    keys = sorted(set(rows) & set(reference))
    ok_a = [float(rows[k]['success']) for k in keys]
    ok_b = [float(reference[k]['success']) for k in keys]
    s2 = statistics.paired([rows[k]['stage2_steps'] for k in keys], [reference[k]['stage2_steps'] for k in keys])
    total = statistics.paired([rows[k]['stage1_steps'] + rows[k]['stage2_steps'] for k in keys],
                              [reference[k]['stage1_steps'] + reference[k]['stage2_steps'] for k in keys])
    handover = statistics.paired([handover_yaw_deg(rows[k]) for k in keys],
                                 [handover_yaw_deg(reference[k]) for k in keys])
    acc = statistics.paired(ok_a, ok_b)
    w = statistics.wilson(int(sum(ok_a)), len(keys))
    only_a = sum(1 for a, b in zip(ok_a, ok_b) if a > b)
    only_b = sum(1 for a, b in zip(ok_a, ok_b) if b > a)
    return (f"| `{name}` | {changed(results, ref_results)} | {fmt(w['rate'])} [{fmt(w['low'])}, {fmt(w['high'])}] | "
            f"{len(keys)} | {signed(acc)} | {only_a} / {only_b} | {signed(s2)} | {signed(total)} | "
            f"{handover['diff']:+.1f} [{handover['low']:+.1f}, {handover['high']:+.1f}] | "
            f"{statistics.verdict(acc, 'higher')} | {statistics.verdict(s2, 'lower')} |")


def document(folder: pathlib.Path) -> str:
    reference, ref_results = load(folder / REFERENCE)
    names = [n for n in ORDER if (folder / n / 'trials.jsonl').exists()]
    names += sorted(p.name for p in folder.iterdir()                 # any other variant, e.g. ad hoc
                    if p.name not in (*ORDER, REFERENCE) and (p / 'trials.jsonl').exists())
    lines = [
        '# Ablations of the full planner',
        '',
        'Generated by `make ablations` (`scripts/ablations.sh`, then `python scripts/ablation_doc.py`); '
        'do not edit by hand.',
        '',
        f"The validation shapes (`objects/validation.yaml`, shapes of our own, never the reported novel or "
        f"symmetric objects), {ref_results['trials_per_object']} trials per shape, seed {ref_results['seed']}, "
        'the same trials for every variant. Each variant (a) is paired with `full` on those trials: the '
        'mean paired difference with its 95 % paired-bootstrap interval (the yaw error at stage 2: the '
        'true yaw error, modulo the symmetry, when stage 2 began, or at the end of a trial that never '
        'reached it: what stage 1 left to turn); a verdict says "confirmed" or '
        '"refuted" (for the claim "a is better": higher success or fewer stage-2 pushes) only when an '
        'interval excludes zero, otherwise "not distinguishable". `full`\'s settings were chosen here.',
        '',
        f"`full`: acc {fmt(ref_results['overall']['acc'])} over {len(reference)} trials.",
        '',
        HEADER,
        *[row(n, load(folder / n), reference, ref_results) for n in names],
        '',
    ]
    return '\n'.join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--dir', default=str(REPO / 'out' / 'ablations'))
    parser.add_argument('--out', default=str(REPO / 'docs' / 'ABLATIONS.md'))
    args = parser.parse_args(argv)
    text = document(pathlib.Path(args.dir))
    pathlib.Path(args.out).write_text(text)
    print(f'wrote {args.out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
