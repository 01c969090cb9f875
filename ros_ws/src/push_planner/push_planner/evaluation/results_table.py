"""Markdown tables of evaluation results, beside the paper's table (seed paper, sec. III)."""
from __future__ import annotations

import math

from push_planner.evaluation.failures import CAUSES

# The paper's table: object id -> rotation effort, translation effort (mean, std, max, min), acc.
PAPER_TABLE = {
    1: ((1.19, 0.69, 6.57, 0.54), (0.56, 0.47, 3.00, 0.22), 0.97),
    2: ((1.45, 1.46, 15.13, 0.62), (0.70, 1.02, 6.90, 0.21), 0.93),
    3: ((1.25, 0.79, 7.16, 0.37), (0.73, 0.87, 4.59, 0.22), 1.0),
    4: ((1.11, 0.75, 5.06, 0.49), (0.59, 0.63, 3.58, 0.15), 0.99),
}
STAT_KEYS = ('mean', 'std', 'max', 'min')
HEADER = ('| object | rot mean | rot std | rot max | rot min | trans mean | trans std | trans max '
          '| trans min | acc | stage-2 steps | n rot / n trans |\n'
          '|---|---|---|---|---|---|---|---|---|---|---|---|')


def fmt(value, digits: int = 2) -> str:
    """A number for a table cell ('-' for None or NaN)."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return '-'
    return f'{value:.{digits}f}'


def interval(est: dict, key: str = 'mean', digits: int = 2) -> str:
    """'value [low, high]' of an interval estimate ('-' when there is none)."""
    if est.get('n', 0) == 0:
        return '-'
    return f"{fmt(est[key], digits)} [{fmt(est['low'], digits)}, {fmt(est['high'], digits)}]"


INTERVAL_HEADER = ('| object | symmetry | trials | acc [95 % Wilson] | stage-2 pushes | all pushes '
                   '| rot (removed) | trans (removed) | rot (path) | trans (path) |\n'
                   '|---|---|---|---|---|---|---|---|---|---|')


def interval_row(name: str, obj: dict, prefix: str = '') -> str:
    """One row of INTERVAL_HEADER (means with 95 % bootstrap intervals)."""
    iv = obj['intervals']
    cells = [*([prefix] if prefix else []), name, str(obj.get('symmetry', '-')), str(obj['trials']),
             interval(iv['acc'], 'rate'), interval(iv['stage2_steps'], digits=1),
             interval(iv['all_steps'], digits=1), *(interval(iv[r][e]) for r in ('removed', 'path')
               for e in ('rotation_effort', 'translation_effort'))]
    return '| ' + ' | '.join(cells) + ' |'


def interval_table(results: dict) -> list[str]:
    """Per object and overall: acc, stage-2 pushes and efforts with their 95 % intervals."""
    return [INTERVAL_HEADER, *(interval_row(n, o) for n, o in results['objects'].items()),
            interval_row('**all**', results['overall'])]


CAUSE_HEADER = ('| object | failed | ' + ' | '.join(CAUSES) + ' |\n'
                + '|---|---|' + '---|' * len(CAUSES))


def cause_row(name: str, obj: dict, prefix: str = '') -> str:
    counts = obj['failures']
    cells = [*([prefix] if prefix else []), name, str(sum(counts.values())),
             *(str(counts.get(c, 0)) for c in CAUSES)]
    return '| ' + ' | '.join(cells) + ' |'


def cause_table(results: dict) -> list[str]:
    """Failed trials (ground truth) per object, by cause (failures.py)."""
    return [CAUSE_HEADER, *(cause_row(n, o) for n, o in results['objects'].items()),
            cause_row('**all**', results['overall'])]


def effort_cells(summary: dict) -> list[str]:
    return [fmt(summary.get(k)) for k in STAT_KEYS]


def object_row(name: str, obj: dict, reading: str) -> str:
    e = obj['effort_readings'][reading]
    rot, trans = e['rotation_effort'], e['translation_effort']
    cells = [name, *effort_cells(rot), *effort_cells(trans), fmt(obj['acc']),
             fmt(obj['stage2_steps']['mean'], 1), f"{rot['n']} / {trans['n']}"]
    return '| ' + ' | '.join(cells) + ' |'


def paper_rows() -> list[str]:
    return ['| paper ' + str(i) + ' | ' + ' | '.join(fmt(v) for v in (*rot, *trans, acc))
            + ' | - | - |' for i, (rot, trans, acc) in PAPER_TABLE.items()]


def method_table(results: dict) -> str:
    """results.md: our table under both effort readings, then the paper's."""
    lines = [f"# Evaluation: method `{results['method']}` ({results['path']} path, seed "
             f"{results['seed']}, {results['trials_per_object']} trials per object)", '',
             '## Success, stage-2 pushes and efforts with 95 % intervals', '',
             *interval_table(results), '',
             'Means with 95 % bootstrap intervals; rotation effort in steps per 10 deg, translation '
             'effort in steps per cm.', '',
             '## Causes of the failed trials', '', *cause_table(results), '']
    for reading in ('removed', 'path', 'removed-all'):
        title = {'removed': 'Efforts per unit of initial error removed (the paper\'s reading)',
                 'path': 'Efforts per unit of stage-2 motion (path reading)',
                 'removed-all': 'The paper\'s reading, with the trials that began inside the goal '
                                'region in that dimension'}[reading]
        lines += [f'## {title}', '', HEADER]
        lines += [object_row(n, o, reading) for n, o in results['objects'].items()]
        lines += [object_row('**all**', results['overall'], reading), '']
    lines += ['## The paper (Gao et al. 2020, four different novel objects)', '', HEADER, *paper_rows(), '',
              'Rotation effort: steps per 10 deg; translation effort: steps per cm; '
              'n: trials in each effort statistic (see results.json "definitions").', '']
    return '\n'.join(lines)


def summary_table(all_results: dict) -> str:
    """summary.md: one row per method and object, both readings' means, planning time."""
    lines = ['# Evaluation summary', '',
             '| method | object | acc [95 % Wilson] | rot (removed) | trans (removed) | rot (path) '
             '| trans (path) | stage-2 steps | stage-2 decision ms (median) |',
             '|---|---|---|---|---|---|---|---|---|']
    for method, res in all_results.items():
        for name, obj in [*res['objects'].items(), ('**all**', res['overall'])]:
            r = obj['effort_readings']
            t = obj['planning_time_ms']['stage2']
            lines.append('| ' + ' | '.join([
                method, name, interval(obj['intervals']['acc'], 'rate'),
                fmt(r['removed']['rotation_effort']['mean']), fmt(r['removed']['translation_effort']['mean']),
                fmt(r['path']['rotation_effort']['mean']), fmt(r['path']['translation_effort']['mean']),
                fmt(obj['stage2_steps']['mean'], 1), fmt(t.get('median'), 1)]) + ' |')
    return '\n'.join(lines) + '\n'


def signed_interval(c: dict, key: str = 'diff', digits: int = 2) -> str:
    """'+d [+low, +high]' of a paired comparison ('-' when no trial pairs)."""
    if c.get('n', 0) == 0:
        return '-'
    if any(v is None or math.isnan(v) for v in (c[key], c['low'], c['high'])):
        return '-'
    return f"{c[key]:+.{digits}f} [{c['low']:+.{digits}f}, {c['high']:+.{digits}f}]"


COMPARISON_HEADER = ('| paired trials | acc a - b | stage-2 pushes a - b | stage-2 pushes a / b '
                     '| all pushes a / b | rot (removed) a - b | trans (removed) a - b | rot (path) a - b '
                     '| trans (path) a - b |')


def comparison_cells(c: dict) -> list[str]:
    """The cells of COMPARISON_HEADER for statistics.compare_methods' result."""
    def ratio_cell(ratio: dict) -> str:
        return '-' if ratio['n'] == 0 or math.isnan(ratio['ratio']) else \
            f"{ratio['ratio']:.2f} [{ratio['low']:.2f}, {ratio['high']:.2f}]"
    return [str(c['n']), signed_interval(c['acc']), signed_interval(c['stage2_steps'], digits=1),
            ratio_cell(c['stage2_ratio']), ratio_cell(c['all_ratio']), *(signed_interval(c[r][e]) for r in ('removed', 'path')
                          for e in ('rotation_effort', 'translation_effort'))]
