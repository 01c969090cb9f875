"""scripts/seed_check.py: the draws' summary and the variant paired with `full` on the same trials."""
import importlib.util
import json
import pathlib

_SCRIPT = pathlib.Path(__file__).resolve().parents[4] / 'scripts' / 'seed_check.py'
_SPEC = importlib.util.spec_from_file_location('seed_check', _SCRIPT)
check = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(check)


def trial(index: int, seed: int, success: bool = True, stage1: int = 5, stage2: int = 1,
          rot=None) -> dict:
    return {'object': 'half_disk', 'trial': index, 'seed': seed, 'success': success,
            'stage1_steps': stage1, 'stage2_steps': stage2, 'efforts': {'removed': [rot, None]}}


def test_the_variant_is_paired_with_full_per_draw_and_pooled():
    # Two draws whose trial indices coincide: only each trial's own seed tells them apart.
    full = {0: [trial(0, 10, stage2=2), trial(1, 11, stage1=30, stage2=6, rot=3.0)],
            1: [trial(0, 20, stage2=1), trial(1, 21, success=False, stage2=26)]}
    variant = {0: [trial(0, 10, stage2=1), trial(1, 11, stage2=2, rot=1.0)],
               1: [trial(0, 20, stage1=30, stage2=1), trial(1, 21, stage2=4, rot=2.0)]}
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
    trials = [trial(0, 1, rot=1.0), trial(1, 1, rot=2.0), trial(2, 1, stage1=30, rot=9.0),
              trial(3, 1, rot=None)]
    row = [c.strip() for c in check.rotation_reading_row(0, 'full', 'half_disk', trials, 30).split('|')[1:-1]]
    assert row == ['0', '`full`', 'half_disk', '3', '4.00', '2.00', '1.50 (9.00)', '1: 9.00, 75 %']
    assert check.rotation_reading_row(0, 'full', 'half_disk', trials[:2], 30).endswith('| 1.00 (2.00) | 0 |')
