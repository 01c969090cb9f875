"""Generates docs/RESULTS.md and docs/success_vs_steps.png from out/eval/*/results.json.

Every number in the document comes from the results files (and compare.json where present);
the paper's numbers come from push_planner.evaluation.results_table.PAPER_TABLE.
`python scripts/results_doc.py [--eval-dir out/eval] [--out docs/RESULTS.md]`
"""
from __future__ import annotations

import argparse
import json
import pathlib
import sys

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / 'ros_ws' / 'src' / 'push_planner'))
from push_perception.transforms import wrap_angle  # noqa: E402
from push_planner.evaluation import metrics  # noqa: E402
from push_planner.evaluation.results_table import HEADER, fmt, object_row, paper_rows  # noqa: E402

METHOD_ORDER = ('full', 'random', 'no-ppe', 'oracle-pcom', 'oracle-model')

DIFFERENCES = """\
- Objects: the paper's four novel objects are shown only in a figure; ours are push_sim's novel
  library (names above), so rows are paired by position only.
- Pusher: fast mode drives the same 5 mm cylinder on an x-y gantry instead of the UR10 arm
  (same contacts and push convention; `arm` mode exists in the sim but is too slow for 2000 trials).
- Poses: initial and target centroid uniform in |x|, |y| <= 0.25 m minus the object's radius, yaw
  uniform in [-180, 180) deg; a target whose goal region already holds the initial pose is drawn
  again. The paper only says "randomly initialized".
- Stage 1 hands over to stage 2 at 2 cm (inside the paper's 5 cm region) or after 30 pushes; the
  goal region is checked before every push in both stages, so a trial can end in stage 1.
- Success is judged on the simulator's ground truth (footprint centroid and yaw), not on the
  planner's mask-based estimate; the planner still decides when to stop from its own estimate.
- The effort definitions are ours (the paper gives none); see above.
- Stage-2 candidates are re-projected onto the convention's push along their line and pushes that
  meet the contact normal at more than ~60 deg (cos < 0.5) are dropped: data generation keeps only
  pushes that move the object, so the FDE never saw grazing pushes that do not. The threshold was
  chosen on the non-symmetric training objects (seed 100), not on these novel objects.
- The planner declares success 1 cm and 2 deg inside the goal region, a margin for its mask-based
  estimate; success is still judged on the ground truth at +-5 cm and +-10 deg.
- None of the four novel objects is rotationally symmetric: for a symmetric shape a mask-defined
  goal has several true yaws, which the ground-truth yaw check above would count as failures."""


def load_results(eval_dir: pathlib.Path) -> dict:
    found = {p.parent.name: json.loads(p.read_text()) for p in sorted(eval_dir.glob('*/results.json'))}
    return dict(sorted(found.items(), key=lambda kv: (METHOD_ORDER.index(kv[0])
                                                       if kv[0] in METHOD_ORDER else 99, kv[0])))


def plot_success(results: dict, path: pathlib.Path) -> None:
    fig, ax = plt.subplots(figsize=(6, 4))
    for method, res in results.items():
        curve = res['overall']['success_vs_stage2_steps']
        ax.plot(range(len(curve)), [c if c is not None else float('nan') for c in curve],
                marker='.', label=method)
    ax.set_xlabel('stage-2 step budget k')
    ax.set_ylabel('fraction of trials succeeded within k stage-2 steps')
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def method_section(method: str, res: dict, eval_dir: pathlib.Path) -> list[str]:
    lines = [f"### `{method}`: {res['description']}", '',
             f"{res['path']} path, seed {res['seed']}, {res['trials_per_object']} trials per object, "
             f"{res['candidates']} stage-2 candidates"
             + (f", {res['oracle_candidates']} simulated per decision"
               if res.get('oracle_candidates') else '')
             + f", models {'trained' if res['models_trained'] else 'UNTRAINED'} ({res['models_dir']}), "
             f"wall time {fmt(res['wall_time_s'], 0)} s; the planner claimed success in "
             f"{res['planner_claimed_success']} trials.", '', HEADER, *paper_rows()]
    for reading in ('removed', 'path'):
        lines += [object_row(f'{name} ({reading})', obj, reading) for name, obj in res['objects'].items()]
        lines.append(object_row(f'**all** ({reading})', res['overall'], reading))
    lines += wrong_way_line(eval_dir / method / 'trials.jsonl')
    cmp_path = eval_dir / method / 'compare.json'
    if cmp_path.exists():
        c = json.loads(cmp_path.read_text())
        models = 'trained' if c['models_trained'] else 'untrained'
        lines += ['', f"Fast path vs node graph on {c['n']} trials (both run "
                      "`planning.episode_loop.run_episode`): ground-truth outcome agrees in "
                      f"{fmt(100 * c['agreement'], 0)} %, the number of pushes in "
                      f"{fmt(100 * c['same_push_count'], 0)} %; over the pushes they have in common, "
                      f"the object pose after a push differs by at most "
                      f"{fmt(1000 * c['max_position_diff'], 2)} mm (median of the per-trial maxima "
                      f"{fmt(1000 * c['median_position_diff'], 2)} mm) and "
                      f"{fmt(c['max_yaw_diff_deg'], 2)} deg (models {models})."]
    return lines + ['']


def wrong_way_line(trials_path: pathlib.Path) -> list[str]:
    """Per object: the share of stage-2 pushes that left the true yaw farther from the target."""
    if not trials_path.exists():
        return []
    counts: dict[str, list[int]] = {}
    for line in trials_path.read_text().splitlines():
        trial = json.loads(line)
        target = trial['target'][2]
        for step in trial['steps']:
            if step['stage'] == 2:
                before = abs(wrap_angle(step['before'][2] - target))
                after = abs(wrap_angle(step['after'][2] - target))
                counts.setdefault(trial['object'], [0, 0])[0] += int(after > before)
                counts[trial['object']][1] += 1
    parts = [f'{name} {fmt(wrong / total if total else None)} of {total}'
             for name, (wrong, total) in counts.items()]
    return ['', 'Stage-2 pushes that turned the object away from its target yaw: ' + ', '.join(parts) + '.']


def timing_table(results: dict) -> list[str]:
    lines = ['| method | stage-1 median ms | stage-1 p95 | stage-2 median ms | stage-2 p95 '
             '| stage-2 max | decisions |',
             '|---|---|---|---|---|---|---|']
    for method, res in results.items():
        t = res['overall']['planning_time_ms']
        s1, s2 = t['stage1'], t['stage2']
        lines.append(f"| {method} | {fmt(s1.get('median'), 1)} | {fmt(s1.get('p95'), 1)} | "
                     f"{fmt(s2.get('median'), 1)} | {fmt(s2.get('p95'), 1)} | {fmt(s2.get('max'), 1)} | "
                     f"{s1['n'] + s2['n']} |")
    return lines


def _claim(results: dict, a: str, b: str, what: str) -> str:
    """One line comparing method a with baseline b on acc and both headline efforts."""
    if a not in results or b not in results:
        return f'- {what}: not measured (needs `{a}` and `{b}`).'
    ra, rb = results[a]['overall'], results[b]['overall']
    d_acc = ra['acc'] - rb['acc']
    d_rot = ra['rotation_effort']['mean'] - rb['rotation_effort']['mean']
    d_tr = ra['translation_effort']['mean'] - rb['translation_effort']['mean']
    better = sum([d_acc > 0.02, d_rot < -0.1, d_tr < -0.1])
    worse = sum([d_acc < -0.02, d_rot > 0.1, d_tr > 0.1])
    verdict = ('confirmed' if better and not worse else 'refuted' if worse and not better
               else 'not shown (differences within noise)' if not better and not worse else 'mixed')
    na, nb = results[a]['trials_per_object'], results[b]['trials_per_object']
    trials = (f'the same {na} trials per object' if na == nb else
              f'{na} vs {nb} trials per object, the fewer being the first of the same seeded sequence')
    return (f'- {what}: **{verdict}**. `{a}` against `{b}` ({trials}): acc {fmt(ra["acc"])} vs '
            f'{fmt(rb["acc"])}, rotation effort {fmt(ra["rotation_effort"]["mean"])} vs '
            f'{fmt(rb["rotation_effort"]["mean"])}, translation effort '
            f'{fmt(ra["translation_effort"]["mean"])} vs {fmt(rb["translation_effort"]["mean"])} '
            '(paper\'s reading; "confirmed" needs acc +0.02 or an effort -0.1 without the opposite).')


def findings(results: dict) -> list[str]:
    return ['## The paper\'s claims, by our numbers', '',
            _claim(results, 'full', 'random', 'CAP samples better candidates than uniform sampling'),
            _claim(results, 'full', 'no-ppe', 'The PPE\'s PCOM helps over PCOM = VCOM'),
            _claim(results, 'oracle-pcom', 'full', 'A perfect PCOM would help further'),
            _claim(results, 'oracle-model', 'full', 'A perfect forward model would help further'), '']


def document(results: dict, eval_dir: pathlib.Path, plot_name: str) -> str:
    reasoning = metrics.__doc__.split('\n\n', 1)[1].strip()
    lines = ['# Results', '',
             'Generated by `python scripts/results_doc.py` from `out/eval/*/results.json` '
             '(written by `ros2 run push_planner evaluate`); do not edit by hand.', '',
             '## Metrics', '', reasoning, '',
             'Tables: rotation effort in steps per 10 deg, translation effort in steps per cm, '
             '`(removed)` rows use the paper\'s reading, `(path)` rows the path reading; n: trials in '
             'each effort statistic.', '', *findings(results), '## Per method, beside the paper', '']
    for method, res in results.items():
        lines += method_section(method, res, eval_dir)
    lines += ['## Success against the stage-2 step budget', '',
              f'![success vs steps]({plot_name})', '',
              'Fraction of all trials that ended inside the goal region (ground truth) having used at '
              'most k stage-2 pushes; k = 26 is acc.', '',
              '| method | ' + ' | '.join(f'k={k}' for k in (0, 5, 10, 15, 20, 26)) + ' |',
              '|---|' + '---|' * 6]
    for method, res in results.items():
        curve = res['overall']['success_vs_stage2_steps']
        lines.append(f'| {method} | ' + ' | '.join(fmt(curve[k]) for k in (0, 5, 10, 15, 20, 26)) + ' |')
    lines += ['', '## Planning time per decision', '',
              'Time in `TwoStagePlanner.decide` per executed push (oracle-model: plus the simulated '
              'look-ahead), one CPU thread.', '', *timing_table(results), '',
              '## How we differ from the paper\'s protocol', '', DIFFERENCES, '']
    return '\n'.join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--eval-dir', default=str(REPO / 'out' / 'eval'))
    p.add_argument('--out', default=str(REPO / 'docs' / 'RESULTS.md'))
    args = p.parse_args(argv)
    eval_dir, out = pathlib.Path(args.eval_dir), pathlib.Path(args.out)
    results = load_results(eval_dir)
    if not results:
        print(f'results_doc: no */results.json under {eval_dir}', file=sys.stderr)
        return 1
    plot = out.parent / 'success_vs_steps.png'
    plot_success(results, plot)
    out.write_text(document(results, eval_dir, plot.name))
    print(f'wrote {out} and {plot} from {len(results)} methods')
    return 0


if __name__ == '__main__':
    sys.exit(main())
