"""Evaluation metrics on hand-made episodes with known answers (no simulator)."""
import math

import pytest

from push_planner.evaluation import metrics
from push_planner.evaluation.metrics import StepRecord, TrialRecord

DEG = math.radians(1.0)


def _trial(initial, target, steps):
    """A trial whose final pose is the last step's `after` (or the initial pose)."""
    recs = [StepRecord(stage, before, after, 0.01 * stage) for stage, before, after in steps]
    return TrialRecord(initial, target, recs[-1].after if recs else initial, recs)


def _rotating_trial():
    """Stage 1 moves 20 cm without turning; stage 2 turns 90 deg in 3 pushes and moves 1 cm."""
    a, b = (0.0, 0.0, 0.0), (0.2, 0.0, 0.0)
    c = (0.2, 0.01, 30 * DEG)
    d = (0.2, 0.01, 60 * DEG)
    e = (0.2, 0.01, 90 * DEG)
    return _trial(a, (0.2, 0.0, 90 * DEG), [(1, a, b), (2, b, c), (2, c, d), (2, d, e)])


def test_success_is_judged_on_the_true_pose_with_wrapping():
    t = _rotating_trial()
    assert metrics.succeeded(t)
    t.final = (0.2, 0.049, 90 * DEG + 9.9 * DEG)
    assert metrics.succeeded(t)
    t.final = (0.2, 0.051, 90 * DEG)
    assert not metrics.succeeded(t)
    t.final = (0.2, 0.0, 100.5 * DEG)
    assert not metrics.succeeded(t)
    wrapped = TrialRecord((0, 0, 0), (0, 0, math.pi - 3 * DEG), (0, 0, -math.pi + 3 * DEG))
    assert metrics.succeeded(wrapped)             # 6 deg apart across +-180


def test_efforts_count_stage2_steps_per_unit_removed_and_travelled():
    t = _rotating_trial()
    assert metrics.stage2_steps(t) == 3
    rot, trans = metrics.efforts(t, 'removed')
    # 90 deg of yaw error removed by 3 stage-2 pushes: 3 / 9; 20 - 1 = 19 cm removed: 3 / 19.
    assert rot == pytest.approx(3 / 9)
    assert trans == pytest.approx(3 / 19)
    rot, trans = metrics.efforts(t, 'path')
    # Stage 2 travelled 90 deg and 1 cm (stage 1's 20 cm do not count).
    assert rot == pytest.approx(3 / 9)
    assert trans == pytest.approx(3 / 1)


def test_path_sums_absolute_motion_across_the_wrap():
    a, b = (0.0, 0.0, math.pi - 5 * DEG), (0.0, 0.0, -math.pi + 5 * DEG)   # +10 deg across 180
    t = _trial((0.0, 0.0, math.pi - 25 * DEG), (0.0, 0.0, -math.pi + 5 * DEG),
               [(2, a, b), (2, b, a)])                                         # there and back
    rot, _ = metrics.stage2_path(t)
    assert rot == pytest.approx(20 * DEG)
    assert metrics.efforts(t, 'path')[0] == pytest.approx(2 / 2)
    assert metrics.efforts(t, 'path')[1] is None                               # no translation


def test_small_or_negative_denominators_and_no_stage2_are_excluded_and_counted():
    stage1_only = _trial((0, 0, 0), (0.1, 0, 0), [(1, (0, 0, 0), (0.1, 0, 0))])
    worse = _trial((0.0, 0, 0), (0.1, 0.0, 20 * DEG),                            # rotation grows
                   [(2, (0.0, 0, 0), (0.1, 0.0, -10 * DEG))])
    good = _rotating_trial()
    assert metrics.efforts(stage1_only, 'removed') == (None, None)
    assert metrics.efforts(worse, 'removed') == (None, pytest.approx(1 / 10))   # 20 -> 30 deg
    summary = metrics.effort_summary([stage1_only, worse, good], 'removed')
    rot = summary['rotation_effort']
    assert rot['n'] == 1 and rot['mean'] == pytest.approx(1 / 3)
    assert rot['excluded_no_stage2'] == 1 and rot['excluded_small_denominator'] == 1
    assert summary['translation_effort']['n'] == 2


def test_the_removed_reading_leaves_out_what_a_trial_did_not_ask_for():
    """Begun 1 cm from the target centroid, 7 pushes that turn the object 120 deg and end 8 mm
    from it ask for no translation: 7 / 0.2 cm = 35 steps/cm only under `removed-all`."""
    a, b = (0.01, 0.0, 0.0), (0.008, 0.0, 120 * DEG)
    turn = _trial(a, (0.0, 0.0, 120 * DEG), [(2, a, b)] * 7)
    assert metrics.efforts(turn, 'removed') == (pytest.approx(7 / 12), None)
    assert metrics.efforts(turn, 'removed-all') == (pytest.approx(7 / 12), pytest.approx(35.0))
    summary = metrics.effort_summary([turn], 'removed')['translation_effort']
    assert summary['excluded_not_asked'] == 1 and summary['excluded_small_denominator'] == 0
    still = _trial(a, (0.2, 0.0, 5 * DEG), [(2, a, (0.15, 0.0, 0.0))])         # yaw: inside 10 deg
    assert metrics.efforts(still, 'removed') == (None, pytest.approx(1 / 14))


def test_stats_success_curve_and_object_summary():
    s = metrics.stats([1.0, 3.0, None])
    assert s == {'mean': 2.0, 'std': 1.0, 'max': 3.0, 'min': 1.0, 'n': 2}
    assert math.isnan(metrics.stats([])['mean'])
    good = _rotating_trial()                                                   # 3 stage-2 pushes
    failed = _trial((0, 0, 0), (0.2, 0, 0), [(2, (0, 0, 0), (0.01, 0, 0))])
    instant = _trial((0, 0, 0), (0.01, 0, 0), [])                              # in the region at once
    curve = metrics.success_curve([good, failed, instant], 4)
    assert curve == pytest.approx([1 / 3, 1 / 3, 1 / 3, 2 / 3, 2 / 3])
    obj = metrics.object_summary([good, failed, instant], 26)
    assert obj['trials'] == 3 and obj['acc'] == pytest.approx(2 / 3)
    assert obj['rotation_effort'] == obj['effort_readings']['removed']['rotation_effort']
    assert obj['stage2_steps']['max'] == 3 and obj['stage2_steps']['min'] == 0
    times = obj['planning_time_ms']
    assert times['stage1']['n'] == 1 and times['stage1']['median'] == pytest.approx(10.0)
    assert times['stage2']['n'] == 4 and times['stage2']['max'] == pytest.approx(20.0)
    with pytest.raises(ValueError):
        metrics.efforts(good, 'steps')


def test_symmetric_objects_are_scored_modulo_their_symmetry():
    def ends_off_by(deg, symmetry):
        return TrialRecord((0, 0, 0), (0.1, 0, 0.3), (0.1, 0.01, 0.3 + deg * DEG), symmetry=symmetry)

    assert metrics.succeeded(ends_off_by(90, 4))          # a square off by 90 deg is reached
    assert metrics.succeeded(ends_off_by(-187, 4))        # ... and off by -180 - 7 deg
    assert not metrics.succeeded(ends_off_by(50, 4))      # 40 deg from the nearest square yaw
    assert not metrics.succeeded(ends_off_by(90, 2))      # a long box off by 90 deg is not
    assert metrics.succeeded(ends_off_by(180, 2))
    assert not metrics.succeeded(ends_off_by(90, 1))
    assert metrics.succeeded(ends_off_by(123, 'continuous'))
    assert metrics.yaw_error(100 * DEG, 3) == pytest.approx(20 * DEG)
    with pytest.raises(ValueError, match='symmetry'):
        metrics.yaw_error(0.1, 0)


def test_removed_effort_counts_only_the_error_modulo_symmetry():
    # A square at 70 deg from its target is 20 deg from an equivalent yaw: 2 stage-2 pushes that
    # end on it removed 20 deg (modulo 90), not 70; a disc has no rotation error to remove.
    steps = [StepRecord(2, (0.1, 0, 70 * DEG), (0.1, 0, 80 * DEG)),
             StepRecord(2, (0.1, 0, 80 * DEG), (0.1, 0, 90 * DEG))]
    square = TrialRecord((0, 0, 70 * DEG), (0.1, 0, 0.0), (0.1, 0, 90 * DEG), steps, symmetry=4)
    assert metrics.efforts(square, 'removed')[0] == pytest.approx(2 / 2)
    disc = TrialRecord((0, 0, 70 * DEG), (0.1, 0, 0.0), (0.1, 0, 90 * DEG), steps,
                       symmetry='continuous')
    assert metrics.efforts(disc, 'removed') == (None, pytest.approx(2 / 10))
    assert metrics.efforts(disc, 'path')[0] == pytest.approx(2 / 2)   # it did turn 20 deg


def test_object_summary_has_intervals():
    trials = [_rotating_trial() for _ in range(9)] + [TrialRecord((0, 0, 0), (0.2, 0, 0), (0, 0, 0))]
    iv = metrics.object_summary(trials)['intervals']
    assert iv['acc']['rate'] == pytest.approx(0.9) and iv['acc']['low'] < 0.9 < iv['acc']['high']
    assert iv['stage2_steps']['mean'] == pytest.approx(2.7)
    assert iv['all_steps']['mean'] == pytest.approx(3.6)                # 1 stage-1 push each, too
    assert iv['removed']['rotation_effort']['n'] == 9
    assert iv['removed']['rotation_effort']['low'] == pytest.approx(1 / 3)   # all equal
