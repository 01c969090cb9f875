"""scripts/seed_check.py: make eval's figures per trial seed, the targets each draw misses, the
rotation effort read three ways, and a variant paired with `full` on the same trials."""
import importlib.util
import json
import pathlib

_SCRIPT = pathlib.Path(__file__).resolve().parents[4] / 'scripts' / 'seed_check.py'
_SPEC = importlib.util.spec_from_file_location('seed_check', _SCRIPT)
check = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(check)


def trial(obj: str, index: int, success: bool, stage2: int, rotation=None, translation=None) -> dict:
    return {'object': obj, 'trial': index, 'seed': index, 'success': success, 'stage1_steps': 5,
            'stage2_steps': stage2, 'efforts': {'removed': [rotation, translation]}}


def cells(text: str, seed: int, name: str) -> list[str]:
    line = next(line for line in text.splitlines() if line.startswith(f'| {seed} | {name} |'))
    return [c.strip() for c in line.split('|')[1:-1]]


def test_the_summary_gives_each_draw_its_figures_and_missed_targets():
    full = ([trial('a', i, True, 1, 0.5, 0.3) for i in range(10)]
            + [trial('b', i, i > 0, 2, 1.9 if i == 0 else 1.0, 0.4) for i in range(10)])
    paper = [trial('a', i, True, 5) for i in range(10)] + [trial('b', i, True, 2) for i in range(10)]
    text = check.summary({4: {'full': full, 'paper': paper}})
    a, b, overall = cells(text, 4, 'a'), cells(text, 4, 'b'), cells(text, 4, 'all')
    assert a[3].startswith('1.00 [') and a[4].startswith('0.20 [') and a[-1] == 'none'
    assert b[3].startswith('0.90 [') and b[4].startswith('1.00 [')
    assert b[5].startswith('1.09 [') and b[5].endswith('(10)')       # (1.9 + 9 x 1.0) / 10
    assert b[-1] == 'acc < 0.97, stage-2 pushes > 0.8 x paper'       # 1.09 is not above 1.1
    assert overall[3].startswith('0.95 [') and overall[4].startswith('0.43 [')   # 30 / 70
    assert overall[-1] == 'acc < 0.99'                                # efforts are per object only
    assert '| pooled |' not in text                                   # one draw: nothing to pool


def test_draws_are_pooled_and_paired_trial_by_trial():
    """Two draws of the same object: trial 0 of each has its own seed, so the pooled ratio pairs
    each full trial with its own paper trial (1 + 3 against 2 + 6 pushes)."""
    draw = lambda seed, n_full, n_paper: {
        'full': [dict(trial('a', 0, True, n_full, 1.0, 0.5), seed=seed)],
        'paper': [dict(trial('a', 0, True, n_paper), seed=seed)]}
    text = check.summary({1: draw(11, 1, 2), 2: draw(22, 3, 6)})
    pooled = cells(text, 'pooled', 'a')
    assert pooled[2] == '2' and pooled[4].startswith('0.50 [')
    assert cells(text, 1, 'a')[4].startswith('0.50 [') and cells(text, 2, 'all')[2] == '1'


def test_an_object_without_stage2_pushes_misses_no_effort_target():
    full = [trial('a', i, True, 0) for i in range(5)]
    paper = [trial('a', i, True, 3) for i in range(5)]
    a = cells(check.summary({0: {'full': full, 'paper': paper}}), 0, 'a')
    assert a[4].startswith('0.00 [') and a[5] == '- (0)' and a[-1] == 'none'


def half_disk_trial(index: int, seed: int, success: bool = True, stage1: int = 5, stage2: int = 1,
          rot=None) -> dict:
    return {'object': 'half_disk', 'trial': index, 'seed': seed, 'success': success,
            'stage1_steps': stage1, 'stage2_steps': stage2, 'efforts': {'removed': [rot, None]}}


def test_the_variant_is_paired_with_full_per_draw_and_pooled():
    # Two draws whose trial indices coincide: only each trial's own seed tells them apart.
    t = half_disk_trial
    full = {0: [t(0, 10, stage2=2), t(1, 11, stage1=30, stage2=6, rot=3.0)],
            1: [t(0, 20, stage2=1), t(1, 21, success=False, stage2=26)]}
    variant = {0: [t(0, 10, stage2=1), t(1, 11, stage2=2, rot=1.0)],
               1: [t(0, 20, stage1=30, stage2=1), t(1, 21, stage2=4, rot=2.0)]}
    results = {s: {'full': full[s], 'paper': full[s], 'later': variant[s]} for s in (0, 1)}
    text = check.summary(results, ('later', {'stage1_lookahead_after': 0}))
    assert '`stage1_lookahead_after=0`' in text
    rows = {tuple(c.strip() for c in line.split('|')[1:3]): [c.strip() for c in line.split('|')[1:-1]]
            for line in text.split('against `full`')[1].splitlines() if line.startswith('| ')}
    seed0, pooled = rows[('0', 'all')], rows[('pooled', 'all')]
    assert seed0[2] == '2' and pooled[2] == '4'
    assert seed0[3].startswith('-2.50 [')           # stage-2 pushes: 1 and 2 against 2 and 6
    assert seed0[4].startswith('-15.00 [')          # pushes in all: 6 and 7 against 7 and 36
    assert pooled[3].startswith('-6.75 [')          # -1, -4, 0 and -22 over the four trials
    assert rows[('1', 'all')][5] == '0 / 1'         # only the variant succeeded in draw 1's trial 1
    assert seed0[6] == '1 / 0' and pooled[6] == '1 / 1'   # stage 1 at its limit (30): full / variant
    assert pooled[7].startswith('1.50 [') and pooled[7].endswith('(2)')


def test_a_finished_run_is_kept_only_with_the_same_seed_trials_and_fields(tmp_path):
    (tmp_path / 'trials.jsonl').write_text('')
    (tmp_path / 'results.json').write_text(json.dumps(
        {'seed': 3, 'trials_per_object': 100, 'planner_overrides': {'stage1_lookahead_after': 0}}))
    assert check.finished(tmp_path, 3, 100, {'stage1_lookahead_after': 0})
    assert not check.finished(tmp_path, 4, 100, {'stage1_lookahead_after': 0})
    assert not check.finished(tmp_path, 3, 50, {'stage1_lookahead_after': 0})
    assert not check.finished(tmp_path, 3, 100, {})
    assert not check.finished(tmp_path / 'missing', 3, 100, {})


def test_the_rotation_effort_is_read_with_its_median_its_largest_trial_and_the_stalls():
    t = half_disk_trial
    trials = [t(0, 1, rot=1.0), t(1, 1, rot=2.0), t(2, 1, stage1=30, rot=9.0), t(3, 1, rot=None)]
    row = [c.strip() for c in check.rotation_reading_row(0, 'full', 'half_disk', trials, 30).split('|')[1:-1]]
    assert row == ['0', '`full`', 'half_disk', '3', '4.00', '2.00', '1.50 (9.00)', '1: 9.00, 75 %']
    assert check.rotation_reading_row(0, 'full', 'half_disk', trials[:2], 30).endswith('| 1.00 (2.00) | 0 |')
