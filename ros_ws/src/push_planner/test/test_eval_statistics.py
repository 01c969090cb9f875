"""Intervals and paired comparisons (statistics.py) on data with known answers."""
import math

import numpy as np
import pytest

from push_planner.evaluation import statistics as st


@pytest.mark.parametrize('k, n, low, high', [
    (0, 10, 0.0, 0.2775), (10, 10, 0.7225, 1.0), (5, 10, 0.2366, 0.7634),
    (93, 100, 0.8625, 0.9657), (1, 20, 0.0089, 0.2361)])
def test_wilson_matches_published_values(k, n, low, high):
    w = st.wilson(k, n)
    assert w['rate'] == pytest.approx(k / n)
    assert w['low'] == pytest.approx(low, abs=1e-4) and w['high'] == pytest.approx(high, abs=1e-4)


def test_wilson_edge_cases():
    assert math.isnan(st.wilson(0, 0)['rate']) and st.wilson(0, 0)['n'] == 0
    with pytest.raises(ValueError, match='successes'):
        st.wilson(11, 10)


def test_bootstrap_is_reproducible_and_drops_missing_values():
    v = np.random.default_rng(1).normal(3.0, 1.0, 40).tolist() + [None, float('nan')]
    a, b = st.bootstrap_mean(v, seed=7), st.bootstrap_mean(v, seed=7)
    assert a == b and a['n'] == 40
    assert a['low'] < a['mean'] < a['high']
    assert st.bootstrap_mean(v, seed=8)['low'] != a['low']
    assert st.bootstrap_mean([None])['n'] == 0 and math.isnan(st.bootstrap_mean([])['mean'])


def test_bootstrap_interval_covers_the_true_mean_about_95_percent_of_the_time():
    rng = np.random.default_rng(0)
    covered = 0
    for rep in range(200):
        b = st.bootstrap_mean(rng.exponential(2.0, 60), resamples=1000, seed=rep)
        covered += b['low'] <= 2.0 <= b['high']
    assert 0.88 <= covered / 200 <= 0.99


def test_paired_difference_finds_a_small_shift_under_large_trial_to_trial_spread():
    rng = np.random.default_rng(2)
    b = rng.normal(0.0, 10.0, 100)               # trials differ a lot from each other ...
    a = b + 0.3 + rng.normal(0.0, 0.1, 100)      # ... method a is 0.3 higher on every trial
    c = st.paired(a.tolist(), b.tolist())
    assert c['n'] == 100 and c['diff'] == pytest.approx(0.3, abs=0.03)
    assert 0 < c['low'] < 0.3 < c['high']
    assert st.verdict(c, 'higher') == st.CONFIRMED and st.verdict(c, 'lower') == st.REFUTED
    # Unpaired, the same shift is lost in the spread: the two means' intervals overlap widely.
    assert st.bootstrap_mean(a)['low'] < st.bootstrap_mean(b)['high']


def test_paired_null_difference_is_not_distinguishable_and_none_pairs_are_dropped():
    rng = np.random.default_rng(3)
    a, b = rng.normal(1.0, 1.0, 80).tolist(), rng.normal(1.0, 1.0, 80).tolist()
    a[0], b[1] = None, float('nan')
    c = st.paired(a, b)
    assert c['n'] == 78 and c['low'] < 0 < c['high']
    assert st.verdict(c, 'higher') == st.NOT_DISTINGUISHABLE
    few = st.paired([1.0, 1.1, 1.2], [0.0, 0.1, 0.2])            # +1 on each of 3 trials
    assert few['low'] == pytest.approx(1.0) and st.verdict(few, 'higher') == st.NOT_DISTINGUISHABLE
    with pytest.raises(ValueError, match='equal lengths'):
        st.paired([1.0], [1.0, 2.0])


def test_paired_ratio_and_claim_verdicts():
    rng = np.random.default_rng(4)
    b = rng.integers(5, 20, 100).astype(float)
    r = st.paired_ratio((0.5 * b).tolist(), b.tolist())
    assert r['ratio'] == pytest.approx(0.5) and r['low'] == pytest.approx(0.5)
    assert math.isnan(st.paired_ratio([1.0], [0.0])['ratio'])
    assert st.claim_verdict([st.CONFIRMED, st.NOT_DISTINGUISHABLE]) == st.CONFIRMED
    assert st.claim_verdict([st.REFUTED, st.NOT_DISTINGUISHABLE]) == st.REFUTED
    assert st.claim_verdict([st.REFUTED, st.CONFIRMED]) == 'mixed'
    assert st.claim_verdict([st.NOT_DISTINGUISHABLE]) == st.NOT_DISTINGUISHABLE


def _row(obj, trial, success, steps, rot, trans, stage1=10):
    return {'object': obj, 'trial': trial, 'success': success, 'stage1_steps': stage1, 'stage2_steps': steps,
            'efforts': {'removed': [rot, trans], 'path': [rot, trans]}}


def test_compare_methods_pairs_by_object_and_trial_index():
    rng = np.random.default_rng(5)
    rows_b, rows_a = [], []
    for obj in ('a', 'b'):
        for i in range(60):
            steps = int(rng.integers(4, 20))
            rows_b.append(_row(obj, i, bool(rng.random() < 0.8), steps, 1.5, 0.7))
            # method a: every trial succeeds, with half the stage-2 pushes (and twice the stage-1
            # pushes); one effort missing
            rows_a.append(_row(obj, i, True, steps // 2, None if i == 0 else 1.0, 0.7, stage1=20))
    rows_a = rows_a[::-1] + [_row('c', 0, True, 1, 1.0, 1.0)]      # order and extra trials
    c = st.compare_methods(rows_a, rows_b[:100])                    # b ran 100 of the 120
    assert c['n'] == 100
    acc_b = np.mean([r['success'] for r in rows_b[:100]])
    assert c['acc']['diff'] == pytest.approx(1 - acc_b)
    assert c['stage2_ratio']['high'] < 0.55
    both = [(20 + r['stage2_steps'] // 2, 10 + r['stage2_steps']) for r in rows_b[:100]]
    assert c['all_ratio']['ratio'] == pytest.approx(sum(a for a, _ in both) / sum(b for _, b in both))
    assert c['removed']['rotation_effort']['n'] == 98      # trial 0 of 'a' and of 'b'
    assert c['removed']['rotation_effort']['diff'] == pytest.approx(-0.5)
    assert c['removed']['translation_effort']['diff'] == 0.0
    v = st.comparison_verdicts(c)
    assert v == {'acc': st.CONFIRMED, 'stage2_steps': st.CONFIRMED,
                 'rotation_effort': st.CONFIRMED, 'translation_effort': st.NOT_DISTINGUISHABLE}
