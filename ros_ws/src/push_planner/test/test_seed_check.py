"""scripts/seed_check.py: make eval's figures per trial seed, and the targets each draw misses."""
import importlib.util
import pathlib

_SCRIPT = pathlib.Path(__file__).resolve().parents[4] / 'scripts' / 'seed_check.py'
_SPEC = importlib.util.spec_from_file_location('seed_check', _SCRIPT)
check = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(check)


def trial(obj: str, index: int, success: bool, stage2: int, rotation=None, translation=None) -> dict:
    return {'object': obj, 'trial': index, 'seed': index, 'success': success, 'stage2_steps': stage2,
            'efforts': {'removed': [rotation, translation]}}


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
