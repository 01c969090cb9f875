"""scripts/outline_check.py: the summary of both planners on random outlines."""
import importlib.util
import pathlib

_SCRIPT = pathlib.Path(__file__).resolve().parents[4] / 'scripts' / 'outline_check.py'
_SPEC = importlib.util.spec_from_file_location('outline_check', _SCRIPT)
check = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(check)


def trial(obj: str, index: int, success: bool, cause=None, stage1: int = 5, stage2: int = 1) -> dict:
    return {'object': obj, 'trial': index, 'success': success, 'cause': cause,
            'stage1_steps': stage1, 'stage2_steps': stage2}


def test_the_summary_counts_causes_and_pairs_the_planners():
    full = [trial('a', 0, True), trial('a', 1, True), trial('b', 0, False, 'false success'),
            trial('b', 1, True)]
    paper = [trial('a', 0, False, 'step limit', stage2=26), trial('a', 1, True, stage2=4),
             trial('b', 0, False, 'tipped over', stage2=2), trial('b', 1, True, stage2=3)]
    text = check.summary({7: {'full': full, 'paper': paper}})
    rows = {line.split('|')[2].strip(): [c.strip() for c in line.split('|')[1:-1]]
            for line in text.splitlines() if line.startswith('| 7 | `')}
    causes = list(check.CAUSES)
    assert rows['`full`'][3].startswith('0.75 [')
    assert rows['`full`'][4 + causes.index('false success')] == '1'
    assert rows['`paper`'][3].startswith('0.50 [')
    assert rows['`paper`'][4 + causes.index('step limit')] == '1'
    assert rows['`paper`'][4 + causes.index('tipped over')] == '1'
    paired = next(line for line in text.splitlines() if line.startswith('| 7 | 4 |'))
    assert '+0.25 [' in paired                    # success: 3 of 4 against 2 of 4
    assert '-7.75 [' in paired                    # stage-2 pushes: 1 each against 26, 4, 2, 3
