"""Interval estimates and paired comparisons of evaluation results (plain numpy, seeded).

- `wilson`: the 95 % Wilson score interval of a success rate (acc).
- `bootstrap_mean`: the mean with a 95 % percentile-bootstrap interval (efforts, stage-2 pushes).
- `paired`: two methods on the same trials (matched by object and trial index): the mean of the
  per-trial differences a - b with a 95 % paired-bootstrap interval; `verdict` says a claim is
  "confirmed" or "refuted" only when that interval excludes zero, and from at least
  `MIN_PAIRS` paired trials (a bootstrap of fewer says nothing).
- `paired_ratio`: mean(a) / mean(b) over the same trials, with a paired-bootstrap interval.

Every bootstrap draws `resamples` resamples of the trials with `np.random.default_rng(seed)`, so
the same data and seed always give the same interval.
"""
from __future__ import annotations

import math

import numpy as np

Z95 = 1.959963984540054          # the standard normal's 97.5 % quantile
RESAMPLES = 4000
SEED = 0
MIN_PAIRS = 10
COMPARED_READINGS = ('removed', 'path')   # paired comparisons: the paper's reading and the path one
EFFORTS = ('rotation_effort', 'translation_effort')
CONFIRMED, REFUTED, NOT_DISTINGUISHABLE = 'confirmed', 'refuted', 'not distinguishable'


def wilson(successes: int, n: int, z: float = Z95) -> dict:
    """{'rate', 'low', 'high', 'n'}: the Wilson score interval (NaN for n = 0)."""
    if n == 0:
        return {'rate': math.nan, 'low': math.nan, 'high': math.nan, 'n': 0}
    if not 0 <= successes <= n:
        raise ValueError(f'successes must be in [0, {n}], got {successes}')
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return {'rate': p, 'low': max(0.0, centre - half), 'high': min(1.0, centre + half), 'n': n}


def _values(values) -> np.ndarray:
    return np.asarray([v for v in values if v is not None and math.isfinite(v)], float)


def _percentile_interval(stats: np.ndarray) -> tuple[float, float]:
    return float(np.percentile(stats, 2.5)), float(np.percentile(stats, 97.5))


def bootstrap_mean(values, resamples: int = RESAMPLES, seed: int = SEED) -> dict:
    """{'mean', 'low', 'high', 'n'} of the values (None and NaN dropped; NaN when none is left)."""
    v = _values(values)
    if len(v) == 0:
        return {'mean': math.nan, 'low': math.nan, 'high': math.nan, 'n': 0}
    rng = np.random.default_rng(seed)
    means = v[rng.integers(0, len(v), (resamples, len(v)))].mean(axis=1)
    low, high = _percentile_interval(means)
    return {'mean': float(v.mean()), 'low': low, 'high': high, 'n': int(len(v))}


def _pairs(a, b) -> tuple[np.ndarray, np.ndarray]:
    """The (a, b) pairs where both have a finite value."""
    if len(a) != len(b):
        raise ValueError(f'paired values need equal lengths, got {len(a)} and {len(b)}')
    keep = [(x, y) for x, y in zip(a, b) if x is not None and y is not None
            and math.isfinite(x) and math.isfinite(y)]
    arr = np.asarray(keep, float).reshape(-1, 2)
    return arr[:, 0], arr[:, 1]


def paired(a, b, resamples: int = RESAMPLES, seed: int = SEED) -> dict:
    """{'diff', 'low', 'high', 'n', 'mean_a', 'mean_b'}: mean of a - b over the trials where both
    have a value, with its paired-bootstrap interval (trials resampled together)."""
    x, y = _pairs(a, b)
    if len(x) == 0:
        return {'diff': math.nan, 'low': math.nan, 'high': math.nan, 'n': 0,
                'mean_a': math.nan, 'mean_b': math.nan}
    d = x - y
    rng = np.random.default_rng(seed)
    means = d[rng.integers(0, len(d), (resamples, len(d)))].mean(axis=1)
    low, high = _percentile_interval(means)
    return {'diff': float(d.mean()), 'low': low, 'high': high, 'n': int(len(d)),
            'mean_a': float(x.mean()), 'mean_b': float(y.mean())}


def paired_ratio(a, b, resamples: int = RESAMPLES, seed: int = SEED) -> dict:
    """{'ratio', 'low', 'high', 'n'}: mean(a) / mean(b) over the same trials, paired bootstrap;
    resamples whose mean(b) is 0 are dropped (ratio NaN when mean(b) itself is 0)."""
    x, y = _pairs(a, b)
    if len(x) == 0 or y.mean() == 0:
        return {'ratio': math.nan, 'low': math.nan, 'high': math.nan, 'n': int(len(x))}
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, len(x), (resamples, len(x)))
    num, den = x[idx].mean(axis=1), y[idx].mean(axis=1)
    ratios = num[den > 0] / den[den > 0]
    low, high = _percentile_interval(ratios)
    return {'ratio': float(x.mean() / y.mean()), 'low': low, 'high': high, 'n': int(len(x))}


def verdict(comparison: dict, better: str) -> str:
    """'confirmed' when the paired interval of a - b lies wholly on the `better` side of zero
    ('higher' or 'lower'), 'refuted' when wholly on the other side, else 'not distinguishable'
    (always so from fewer than MIN_PAIRS trials)."""
    if better not in ('higher', 'lower'):
        raise ValueError(f"better must be 'higher' or 'lower', got {better!r}")
    low, high = comparison['low'], comparison['high']
    if comparison['n'] < MIN_PAIRS or math.isnan(low) or math.isnan(high):
        return NOT_DISTINGUISHABLE
    above, below = low > 0, high < 0
    if not (above or below):
        return NOT_DISTINGUISHABLE
    return CONFIRMED if above == (better == 'higher') else REFUTED


def claim_verdict(verdicts) -> str:
    """One verdict for a claim judged on several measures: 'confirmed' (or 'refuted') when some
    measure confirms (refutes) it and none refutes (confirms) it, 'mixed' when both happen."""
    v = set(verdicts)
    if CONFIRMED in v and REFUTED in v:
        return 'mixed'
    return CONFIRMED if CONFIRMED in v else REFUTED if REFUTED in v else NOT_DISTINGUISHABLE



def match_trials(rows_a: list, rows_b: list) -> list[tuple[dict, dict]]:
    """(a, b) pairs of trials.jsonl records of the same trial (same object and trial index), in
    a's order; trials that only one method ran are left out."""
    by_key = {(r['object'], r['trial']): r for r in rows_b}
    return [(r, by_key[(r['object'], r['trial'])]) for r in rows_a
            if (r['object'], r['trial']) in by_key]


def compare_methods(rows_a: list, rows_b: list, resamples: int = RESAMPLES, seed: int = SEED) -> dict:
    """Method a against method b on the trials both ran (trials.jsonl records): paired
    differences a - b in acc, mean stage-2 pushes and both efforts under both readings (only the
    trials where both have an effort), and the ratios of mean stage-2 pushes and of mean pushes in
    all (both stages) a / b."""
    pairs = match_trials(rows_a, rows_b)

    def both(get):
        return [get(a) for a, _ in pairs], [get(b) for _, b in pairs]

    kw = dict(resamples=resamples, seed=seed)
    out = {'n': len(pairs),
           'acc': paired(*both(lambda r: float(r['success'])), **kw),
           'stage2_steps': paired(*both(lambda r: float(r['stage2_steps'])), **kw),
           'stage2_ratio': paired_ratio(*both(lambda r: float(r['stage2_steps'])), **kw),
           'all_ratio': paired_ratio(*both(lambda r: float(r['stage1_steps'] + r['stage2_steps'])), **kw)}
    for reading in COMPARED_READINGS:
        out[reading] = {e: paired(*both(lambda r, i=i: r['efforts'][reading][i]), **kw)
                        for i, e in enumerate(EFFORTS)}
    return out


def comparison_verdicts(c: dict, reading: str = 'removed') -> dict:
    """{measure: verdict} of 'a is better than b': higher acc, fewer stage-2 pushes, lower efforts."""
    return {'acc': verdict(c['acc'], 'higher'), 'stage2_steps': verdict(c['stage2_steps'], 'lower'),
            **{e: verdict(c[reading][e], 'lower') for e in EFFORTS}}
