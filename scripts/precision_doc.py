"""The section "Precise placement and tip-overs" of docs/RESULTS.md, from `make precision`'s outputs.

Every number comes from the results.json / trials.jsonl of the runs under out/precision
(scripts/precision.sh): `full` on the novel library at the paper's goal region (5 cm, 10 deg)
and at 1 cm / 3 deg on the same seeded trials, the novel library at 5 cm / 10 deg without the
objects' heights (no tipping check), the tall shapes (push_sim/objects/tall.yaml) with and
without them, and the PCOM the planner is given at 1 cm / 3 deg on objects whose PCOM lies far
from the VCOM (the PPE's, the VCOM, the true one). The section replaces the one between the markers in docs/RESULTS.md (appended when
there is none); results_doc.py keeps it when it regenerates the rest.

    python scripts/precision_doc.py [--dir out/precision] [--doc docs/RESULTS.md]
"""
from __future__ import annotations

import json
import math
import pathlib
import sys

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / 'ros_ws' / 'src' / 'push_planner'))
sys.path.insert(0, str(REPO / 'scripts'))
from doc_sections import markers, write_section  # noqa: E402
from push_planner.evaluation import failures, statistics  # noqa: E402
from push_planner.evaluation.journal import read_trials  # noqa: E402
from push_planner.evaluation.results_table import interval, signed_interval  # noqa: E402

BEGIN, END = markers('precision')
RUNS = ('region-5cm', 'region-1cm', 'novel-no-heights', 'tall-heights', 'tall-no-heights', 'tall-cautious',
        'far-1cm-ppe', 'far-1cm-vcom', 'far-1cm-true')
FAR = ('far-1cm-ppe', 'far-1cm-vcom', 'far-1cm-true')
UNSAFE = 'safe from tipping'            # in the reason of an episode the tipping check ended
TIPPED_DEG = 15.0                       # tilted more: tipped over (push_sim.world.MAX_TILT)


def run_rows(folder: pathlib.Path) -> tuple[dict, list] | None:
    if not (folder / 'results.json').exists():
        return None
    return json.loads((folder / 'results.json').read_text()), read_trials(folder)


def pushes(row: dict) -> float:
    return float(row['stage1_steps'] + row['stage2_steps'])


def region(res: dict) -> str:
    p = res['protocol']
    return f"{100 * p['position_tolerance_m']:g} cm / {p['orientation_tolerance_deg']:g} deg"


def causes_text(rows: list) -> str:
    counts = failures.cause_counts(r['cause'] for r in rows)
    return ', '.join(f'{c} {n}' for c, n in counts.items() if n) or '-'


def tipped(row: dict) -> bool:
    """Whether the object ended tipped over: the simulator refused it as such, or its final tilt."""
    return 'has tipped over (' in (row['reason'] or '') or (row.get('final_tilt_deg') or 0.0) > TIPPED_DEG


def overrides(res: dict) -> str:
    """The planner fields a run set over its preset, as `field` value, ... ('' for none)."""
    return ', '.join(f'`{k}` {v:g}' for k, v in sorted((res['planner_overrides'] or {}).items()))


def tip_counts(rows: list) -> tuple[int, int, int]:
    """(tipped over by a push, fell before the first one, outline lost but not tipped over)."""
    by_push = sum(1 for r in rows if tipped(r) and pushes(r) > 0)
    placed = sum(1 for r in rows if tipped(r) and pushes(r) == 0)
    lost = sum(1 for r in rows if not tipped(r) and r['cause'] == failures.TIPPED)
    return by_push, placed, lost


def runs_table(runs: dict) -> list[str]:
    lines = ['| run | library | goal region | heights known | trials | acc [95 % Wilson] | all pushes | '
             'failures by cause | tipped by a push | fell when placed | outline lost, not tipped | '
             'ended: no safe push | wall time |', '|---|---|---|---|---|---|---|---|---|---|---|---|---|']
    for name, (res, rows) in runs.items():
        iv = res['overall']['intervals']
        refused = sum(1 for r in rows if UNSAFE in (r['reason'] or ''))
        lines.append(f"| `{name}` | {res['library']} | {region(res)} | "
                     f"{'yes' if res['object_heights'] else 'no'} | {len(rows)} | {interval(iv['acc'], 'rate')} | "
                     f"{interval(iv['all_steps'], digits=1)} | {causes_text(rows)} | "
                     + ' | '.join(map(str, tip_counts(rows))) + f" | {refused} | {res['wall_time_s'] / 60:.1f} min |")
    return lines


def ratio_text(c: dict) -> str:
    return '-' if c['n'] == 0 or c['ratio'] != c['ratio'] else f"{c['ratio']:.2f} [{c['low']:.2f}, {c['high']:.2f}]"


def acc_verdict(acc: dict) -> str:
    worse = statistics.verdict(acc, 'lower')
    return ('a loses accuracy' if worse == statistics.CONFIRMED else
            'a gains accuracy' if worse == statistics.REFUTED else 'not distinguishable')


def pair_cells(rows_a: list, rows_b: list) -> list[str]:
    """Paired a - b on the same trials: n, acc a - b, all pushes a / b, the verdict on acc."""
    pairs = statistics.match_trials(rows_a, rows_b)
    acc = statistics.paired([float(x['success']) for x, _ in pairs], [float(y['success']) for _, y in pairs])
    ratio = statistics.paired_ratio([pushes(x) for x, _ in pairs], [pushes(y) for _, y in pairs])
    return [str(len(pairs)), signed_interval(acc), ratio_text(ratio), acc_verdict(acc)]


def precision_table(tight: tuple, loose: tuple) -> list[str]:
    """Per novel object: acc at both regions and the pushes' ratio on the same trials."""
    lines = ['| object | acc at 5 cm / 10 deg | acc at 1 cm / 3 deg | pushes 5 cm / 10 deg | '
             'pushes 1 cm / 3 deg | pushes 1 cm / 5 cm, paired | failures at 1 cm / 3 deg |',
             '|---|---|---|---|---|---|---|']
    names = list(tight[0]['objects']) + ['**all**']
    for name in names:
        def pick(rows, n=name):
            return rows if n == '**all**' else [r for r in rows if r['object'] == n]
        obj = tight[0]['overall'] if name == '**all**' else tight[0]['objects'][name]
        ref = loose[0]['overall'] if name == '**all**' else loose[0]['objects'][name]
        pairs = statistics.match_trials(pick(tight[1]), pick(loose[1]))
        ratio = statistics.paired_ratio([pushes(x) for x, _ in pairs], [pushes(y) for _, y in pairs])
        lines.append(f"| {name} | {interval(ref['intervals']['acc'], 'rate')} | "
                     f"{interval(obj['intervals']['acc'], 'rate')} | "
                     f"{interval(ref['intervals']['all_steps'], digits=1)} | "
                     f"{interval(obj['intervals']['all_steps'], digits=1)} | {ratio_text(ratio)} | "
                     f"{causes_text(pick(tight[1]))} |")
    return lines


def tall_table(known: tuple, unknown: tuple) -> list[str]:
    """Per tall shape: acc and tip-overs by a push with the heights known and unknown."""
    lines = ['| object | acc, heights known | acc, unknown | tipped by a push, known | tipped by a push, '
             'unknown | ended: no safe push | step limit, known |', '|---|---|---|---|---|---|---|']
    for name in known[0]['objects']:
        a = [r for r in known[1] if r['object'] == name]
        b = [r for r in unknown[1] if r['object'] == name]
        lines.append(f"| {name} | {interval(known[0]['objects'][name]['intervals']['acc'], 'rate')} | "
                     f"{interval(unknown[0]['objects'][name]['intervals']['acc'], 'rate')} | "
                     f"{tip_counts(a)[0]} | {tip_counts(b)[0]} | "
                     f"{sum(1 for r in a if UNSAFE in (r['reason'] or ''))} | "
                     f"{sum(1 for r in a if r['cause'] == failures.STEP_LIMIT)} |")
    return lines


PAIRS = (('region-1cm', 'region-5cm', 'the tighter region against the paper\'s'),
         ('region-5cm', 'novel-no-heights', 'heights known against unknown, novel library'),
         ('tall-heights', 'tall-no-heights', 'heights known against unknown, tall shapes'),
         ('tall-cautious', 'tall-heights', 'safe for every PCOM near the estimate against the estimate alone, tall shapes'),
         ('far-1cm-ppe', 'far-1cm-vcom', 'far PCOMs at 1 cm / 3 deg: the PPE\'s PCOM against the VCOM'),
         ('far-1cm-true', 'far-1cm-ppe', 'far PCOMs at 1 cm / 3 deg: the true PCOM against the PPE\'s'))


def pcom_errors(runs: dict) -> list[str]:
    """A sentence: the mean error (mm) of the PCOM each far-PCOM run planned with (the VCOM's is the
    true PCOM's offset from the outline's centroid)."""
    got = [(n, [r['pcom_error_mm'] for r in runs[n][1] if r.get('pcom_error_mm') is not None]
            if n != 'far-1cm-vcom' else [1000 * math.hypot(*r['pcom_offset']) for r in runs[n][1]])
           for n in FAR if n in runs]
    cells = [f'`{n}` {sum(e) / len(e):.1f} mm' for n, e in got if e]
    return ([f"The PCOM the planner planned with was off the true one by, on average over the trials: "
             f"{', '.join(cells)} (the VCOM's error: the PCOM's offset from the centroid; "
             f"{runs[got[0][0]][0]['library']}: every novel object with its PCOM placed "
             'far toward its outline, scripts/far_pcom_objects.py).', ''] if cells else [])


def section(folder: pathlib.Path) -> str:
    runs = {name: got for name in RUNS if (got := run_rows(folder / name)) is not None}
    lines = [BEGIN, '## Precise placement and tip-overs', '',
             'Generated by `make precision` (scripts/precision.sh, then scripts/precision_doc.py): `full` '
             'through the in-process fast path; every comparison on the same seeded trials. The goal '
             'region is an input (`evaluate --position-tolerance --orientation-tolerance`): the planner '
             'stops and aims inside it by margins that scale with it (`planning.tolerances`), a tighter '
             'region adds stage-2 pushes that stop at 1/2 and 1/4 of the travel (`planning.short_pushes`), '
             'and the trials are scored at it. With the objects\' heights known (`evaluate` gives them unless '
             '`--no-tipping`) the planner never chooses a push its tipping check (`planning.tipping`) '
             'finds unsafe and ends FAILED ("no push is safe from tipping the object over") where none is '
             'left. Tip-overs: trials whose object ended more than 15 deg from upright after a push; apart '
             'from them, tall objects whose random centre of mass lies at their edge fall when placed, and '
             'the planner ends a trial (cause `tipped over`) when the outline stops matching the first mask, '
             'which a thin object\'s 3 mm pixels also do while it stands. The `far-1cm-*` runs give the planner '
             'the PCOM from the PPE (`full`), the VCOM (`no-ppe`) or the true PCOM (`oracle-pcom`) on the '
             'novel objects with their PCOMs placed far from the centroid.', '']
    if runs:
        first = next(iter(runs.values()))[0]
        counts = sorted({res['trials_per_object'] for res, _ in runs.values()}, reverse=True)
        lines += [f"Seed {first['seed']}, {' or '.join(map(str, counts))} trials per object; acc with its 95 % "
                  'Wilson interval, pushes (both stages) with 95 % bootstrap intervals:', '',
                  *runs_table(runs), '']
    if 'tall-cautious' in runs:
        lines += [f"`tall-cautious` plans with {overrides(runs['tall-cautious'][0])}: its tipping check asks a push to be safe for every "
                  'centre of mass that close to the PCOM estimate, not for the estimate alone.', '']
    if 'region-1cm' in runs:
        res = runs['region-1cm'][0]
        lines += [f"`region-1cm` plans with {overrides(res) or 'the preset'}; the planner claimed success in "
                  f"{res['planner_claimed_success']} of its trials.", '']
    if 'region-1cm' in runs and 'region-5cm' in runs:
        lines += ['Per novel object, 1 cm / 3 deg against 5 cm / 10 deg on the same trials (the ratio of '
                  'mean pushes with its 95 % paired-bootstrap interval):', '',
                  *precision_table(runs['region-1cm'], runs['region-5cm']), '']
    if 'tall-heights' in runs and 'tall-no-heights' in runs:
        lines += ['Per tall shape (trials of each object on the same seeds):', '',
                  *tall_table(runs['tall-heights'], runs['tall-no-heights']), '']
    rows = [(a, b, what) for a, b, what in PAIRS if a in runs and b in runs]
    if rows:
        lines += ['Paired a - b (95 % paired-bootstrap intervals; "not distinguishable": the interval of acc '
                  'holds zero):', '',
                  '| a | b | what | paired trials | acc a - b | all pushes a / b | verdict on acc |',
                  '|---|---|---|---|---|---|---|']
        lines += [f'| `{a}` | `{b}` | {what} | ' + ' | '.join(pair_cells(runs[a][1], runs[b][1])) + ' |'
                  for a, b, what in rows]
        lines.append('')
    lines += pcom_errors(runs)
    lines.append(END)
    return '\n'.join(lines) + '\n'


def main() -> int:
    return write_section('precision', section, __doc__.split('\n\n')[0])


if __name__ == '__main__':
    raise SystemExit(main())
