"""Generates docs/RESULTS.md and docs/success_vs_steps.png from out/eval/*/results.json.

Every number in the document comes from the results files (and compare.json where present);
the paper's numbers come from push_planner.evaluation.results_table.PAPER_TABLE.
`python scripts/results_doc.py [--eval-dir out/eval] [--out docs/RESULTS.md]`
"""
from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / 'ros_ws' / 'src' / 'push_planner'))
from push_planner.evaluation import failures, metrics, statistics  # noqa: E402
from push_planner.evaluation.results_table import (CAUSE_HEADER, COMPARISON_HEADER,  # noqa: E402
                                                   HEADER, INTERVAL_HEADER, cause_row,
                                                   comparison_cells, fmt, interval, interval_row,
                                                   object_row, paper_rows)

sys.path.insert(0, str(REPO / 'scripts'))
import doc_sections  # noqa: E402  (the sections that make hardware and make precision write, kept)

METHOD_ORDER = ('paper', 'full', 'paper-random', 'random', 'paper-no-ppe', 'no-ppe',
                'paper-oracle-pcom', 'oracle-pcom', 'paper-oracle-model', 'oracle-model')
FAILURE_TEXT = failures.__doc__.split('\n\n', 1)[1].strip()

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
  `full`'s stage 1 also turns the object (lines beside the PCOM, toward the goal and 30 and 60 deg
  to either side, chosen by the look-ahead's cost-to-go), so many of its trials end in stage 1;
  the paper's stage 1 only translates. The efforts count stage-2 pushes only (the paper's
  definition), so compare the pushes of both stages ("all pushes") too.
- Success is judged on the simulator's ground truth (footprint centroid and yaw), not on the
  planner's mask-based estimate; the planner still decides when to stop from its own estimate.
- The effort definitions are ours (the paper gives none); see above.
- Stage-2 candidates are re-projected onto the convention's push along their line and pushes that
  meet the contact normal at more than ~60 deg (cos < 0.5) are dropped: data generation keeps only
  pushes that move the object, so the FDE never saw grazing pushes that do not. The threshold was
  chosen on the non-symmetric training objects (seed 100), not on these novel objects.
- The planner declares success 5 mm and 2 deg inside the goal region (`stop_margin`, `stop_margin_deg`), a margin
  for its mask-based estimate; success is still judged on the ground truth at +-5 cm and +-10 deg.
- None of the four novel objects is rotationally symmetric. The symmetric objects (a long box, a
  square, a disc) are reported in their own table, their yaw judged modulo the symmetry that their
  YAML declares (`symmetry`), since a mask-defined goal has several equally good true yaws.
- Statistics: the paper reports means without intervals; ours carry 95 % intervals and every
  comparison is paired on the same trials.
- Tuning: thresholds and hyper-parameters are chosen on the training objects or on push_sim's
  validation library (`validation.yaml`, shapes of our own), never on the objects reported here."""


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
    for reading in ('removed', 'path', 'removed-all'):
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
        target, symmetry = trial['target'][2], trial.get('symmetry', 1)
        for step in trial['steps']:
            if step['stage'] == 2:
                before = metrics.yaw_error(step['before'][2] - target, symmetry)
                after = metrics.yaw_error(step['after'][2] - target, symmetry)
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


def load_trials(eval_dir: pathlib.Path, method: str) -> list[dict]:
    """The trials.jsonl records of a method ([] when it did not run)."""
    path = eval_dir / method / 'trials.jsonl'
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def of_object(rows: list[dict], name: str | None) -> list[dict]:
    return rows if name is None else [r for r in rows if r['object'] == name]


# (claim, a, b): "a is better than b" (higher acc, fewer stage-2 pushes, lower efforts).
CLAIMS = (('CAP samples better candidates than uniform sampling', '{p}', '{r}'),
          ("The PPE's PCOM helps over PCOM = VCOM", '{p}', '{n}'),
          ('A perfect PCOM would help further', '{o}', '{p}'),
          ('A perfect forward model would help further', '{m}', '{p}'))
PLANNER_NAMES = {'paper': {'p': 'paper', 'r': 'paper-random', 'n': 'paper-no-ppe',
                           'o': 'paper-oracle-pcom', 'm': 'paper-oracle-model'},
                 'full': {'p': 'full', 'r': 'random', 'n': 'no-ppe', 'o': 'oracle-pcom',
                          'm': 'oracle-model'}}


def header_lines(title: str) -> list[str]:
    """A table's title line and its separator, one '---' per column."""
    return [title, '|---' * (title.count('|') - 1) + '|']


def claims_section(trials: dict) -> list[str]:
    """The paper's claims, each judged on paired intervals of the same trials."""
    lines = ["## The paper's claims, paired on the same trials", '',
             'Each claim "a is better than b" is judged on the trials both methods ran (matched by '
             'object and trial index): the paired 95 % bootstrap interval of the difference a - b in '
             'acc, mean stage-2 pushes and both efforts (paper\'s reading; only trials where both '
             'have a value). A measure confirms the claim when its interval lies wholly on the '
             'better side of zero (acc up; pushes, efforts down) and refutes it when wholly on the '
             'other side; otherwise it cannot tell them apart. The claim is **confirmed** '
             '(**refuted**) when some measure confirms (refutes) it and none does the opposite, '
             '**mixed** when both happen, else **not distinguishable**.', '',
             *header_lines('| claim | planner | a | b | verdict | ' + COMPARISON_HEADER[2:])]
    for claim, a_t, b_t in CLAIMS:
        for planner, names in PLANNER_NAMES.items():
            a, b = a_t.format(**names), b_t.format(**names)
            if not trials.get(a) or not trials.get(b):
                lines.append(f'| {claim} | {planner} | `{a}` | `{b}` | not measured |'
                             + ' - |' * (COMPARISON_HEADER.count('|') - 1))
                continue
            c = statistics.compare_methods(trials[a], trials[b])
            v = statistics.claim_verdict(statistics.comparison_verdicts(c).values())
            lines.append(f'| {claim} | {planner} | `{a}` | `{b}` | **{v}** | '
                         + ' | '.join(comparison_cells(c)) + ' |')
    return lines + ['']


def paired_by_object(title: str, intro: str, pairs: list, trials: dict) -> list[str]:
    """One table per (a, b) pair: per object and overall, paired on the trials both ran."""
    lines = [title, '', intro, '']
    for a, b in pairs:
        if not trials.get(a) or not trials.get(b):
            lines += [f'`{a}` against `{b}`: not measured (needs both).', '']
            continue
        names = list(dict.fromkeys(r['object'] for r in trials[a]))
        lines += [f'`{a}` (a) against `{b}` (b):', '',
                  *header_lines('| object | acc a [95 % Wilson] | acc b [95 % Wilson] | verdict | '
                                + COMPARISON_HEADER[2:])]
        for name in [*names, None]:
            ra, rb = of_object(trials[a], name), of_object(trials[b], name)
            c = statistics.compare_methods(ra, rb)
            matched = statistics.match_trials(ra, rb)
            acc = [statistics.wilson(sum(pair[i]['success'] for pair in matched), len(matched))
                   for i in (0, 1)]
            v = statistics.claim_verdict(statistics.comparison_verdicts(c).values())
            lines.append(f"| {name or '**all**'} | {interval(acc[0], 'rate')} | "
                         f"{interval(acc[1], 'rate')} | {v} | " + ' | '.join(comparison_cells(c)) + ' |')
        lines.append('')
    return lines


def full_vs_paper(trials: dict) -> list[str]:
    return paired_by_object(
        '## `full` against `paper` on the same trials',
        'This project\'s planner (`full`) against the paper\'s method (`paper`), per object, on '
        'the same seeded trials; "stage-2 pushes a / b" is the ratio of the mean stage-2 pushes '
        'with its paired 95 % bootstrap interval, "all pushes a / b" that of the pushes of both '
        'stages (the paper\'s efforts count stage-2 pushes only, and `full`\'s stage 1 also turns '
        'the object); verdict as for the claims ("a is better").',
        [('full', 'paper')], trials)


def oracle_section(results: dict, trials: dict) -> list[str]:
    counts = sorted({results[m]['trials_per_object'] for m in ('oracle-model', 'paper-oracle-model')
                     if m in results})
    runs = ' and '.join(map(str, counts)) or 'no'
    return paired_by_object(
        '## The simulator as the forward model (ceilings), paired',
        f'The oracle-model methods ran the first {runs} trials per object of the same seeded '
        'sequence (`make eval` runs all 100; `make eval ORACLE_TRIALS=25` a quicker first part); '
        'each is compared with its planner on exactly those trials.',
        [('oracle-model', 'full'), ('paper-oracle-model', 'paper')], trials)


def with_method_column(header: str) -> list[str]:
    """A table header (title and separator lines) with a leading 'method' column."""
    title, separator = header.splitlines()
    return ['| method ' + title, '|---' + separator]


def interval_section(results: dict) -> list[str]:
    lines = ['## Success, stage-2 pushes and efforts with 95 % intervals', '',
             'acc with its 95 % Wilson interval; mean stage-2 pushes, mean pushes of both stages and '
             'efforts (rotation: steps per 10 deg, translation: steps per cm) with 95 % bootstrap '
             'intervals.', '',
             *with_method_column(INTERVAL_HEADER)]
    for method, res in results.items():
        lines += [interval_row(n, o, f'`{method}`') for n, o in res['objects'].items()]
        lines.append(interval_row('**all**', res['overall'], f'`{method}`'))
    return lines + ['']


def cause_section(results: dict, title: str = '## Causes of the failed trials',
                  intro: str = 'Every trial that failed on ground truth gets one cause '
                               '(`push_planner.evaluation.failures`). ' + FAILURE_TEXT) -> list[str]:
    lines = [title, '', intro, '', *with_method_column(CAUSE_HEADER)]
    for method, res in results.items():
        lines += [cause_row(n, o, f'`{method}`') for n, o in res['objects'].items()]
        lines.append(cause_row('**all**', res['overall'], f'`{method}`'))
    return lines + ['']


def pushes_after_position(method: str, rows: list[dict]) -> list[str]:
    """For continuous-symmetry objects: the pushes made after the true centroid first entered the
    goal region (what a planner that knows the symmetry does not need)."""
    extra: dict[str, list[int]] = {}
    for r in rows:
        if r.get('symmetry') != 'continuous':
            continue
        inside = [math.dist(p[:2], r['target'][:2]) <= metrics.POSITION_TOLERANCE
                  for p in [r['initial'], *(s['after'] for s in r['steps'])]]
        first = inside.index(True) if True in inside else len(inside) - 1
        extra.setdefault(r['object'], []).append(len(inside) - 1 - first)
    lines = [f'`{method}`, {name}: pushes after its position was first inside the goal region: '
             f'mean {fmt(sum(v) / len(v))}, max {max(v)}, over {len(v)} trials.'
             for name, v in extra.items()]
    return lines + [''] if lines else []


def symmetric_section(eval_dir: pathlib.Path) -> list[str]:
    """The symmetric objects (out/eval/symmetric/<method>), scored modulo their symmetry."""
    sym_dir = eval_dir / 'symmetric'
    results = load_results(sym_dir)
    if not results:
        return []
    trials = {m: load_trials(sym_dir, m) for m in results}
    lines = ['## Symmetric objects, scored modulo their symmetry', '',
             'push_sim\'s symmetric library (`symmetric.yaml`): the yaw error is taken to the nearest '
             'of the yaws that look like the target (a long box: 180 deg apart, a square: 90 deg); '
             'the disc\'s orientation always counts as reached, so its stage-2 pushes should be '
             'none once its position is reached.', '']
    lines += interval_section(results)[4:]
    lines += [line for m in results for line in pushes_after_position(m, trials[m])]
    lines += cause_section(results, '### Causes of the failed trials (symmetric objects)',
                           'Causes as defined above.')
    lines += paired_by_object('### `full` against `paper` on the symmetric objects', 'Paired on '
                              'the same trials.', [('full', 'paper')], trials)
    return lines


def document(results: dict, eval_dir: pathlib.Path, plot_name: str) -> str:
    trials = {m: load_trials(eval_dir, m) for m in results}
    reasoning = metrics.__doc__.split('\n\n', 1)[1].strip()
    lines = ['# Results', '',
             'Generated by `python scripts/results_doc.py` from `out/eval/*/results.json` '
             '(written by `ros2 run push_planner evaluate`); do not edit by hand.', '',
             '## Metrics', '', reasoning, '',
             'Tables: rotation effort in steps per 10 deg, translation effort in steps per cm, '
             '`(removed)` rows use the paper\'s reading, `(path)` rows the path reading, '
             '`(removed-all)` rows the paper\'s reading with the trials that did not ask for that '
             'effort kept; n: trials in each effort statistic.', '', '## Statistics', '',
             statistics.__doc__.split('\n\n', 1)[1].strip(), '',
             *claims_section(trials), *full_vs_paper(trials), *oracle_section(results, trials),
             *interval_section(results), *cause_section(results), *symmetric_section(eval_dir),
             '## Per method, beside the paper', '']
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
    text = document(results, eval_dir, plot.name)
    old = out.read_text() if out.exists() else ''
    for name in ('hardware', 'precision'):     # the sections of make hardware and make precision
        section = doc_sections.kept(old, name)
        if section:
            text = doc_sections.splice(text, section, name)
    out.write_text(text)
    print(f'wrote {out} and {plot} from {len(results)} methods')
    return 0


if __name__ == '__main__':
    sys.exit(main())
