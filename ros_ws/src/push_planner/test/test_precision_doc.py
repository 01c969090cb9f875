"""scripts/precision_doc.py: the precision section from synthetic runs, spliced into RESULTS.md
(scripts/doc_sections.py) and kept there by scripts/results_doc.py."""
import argparse
import importlib.util
import math
import pathlib
import sys

from push_planner.evaluation import evaluate
from push_planner.evaluation.metrics import StepRecord, TrialRecord
from push_planner.evaluation.trials import TrialResult, TrialSpec
from push_planner.planning.causes import CAUSE_NONE, CAUSE_STEP_LIMIT
from push_planner.planning.goal import Goal

REPO = pathlib.Path(__file__).resolve().parents[4]
TARGET = (0.2, 0.0, math.pi / 2)


def _script(name):
    sys.path.insert(0, str(REPO / 'scripts'))
    spec = importlib.util.spec_from_file_location(name, REPO / 'scripts' / f'{name}.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _write(folder: pathlib.Path, outcomes: list, region=(0.05, 10.0), heights=True):
    """One run of `full` on u_block: (pushes, reached) per trial."""
    trials = [TrialSpec(0, 'u_block', i, i, (0.0, 0.0, 0.0), TARGET, (0.0, 0.0)) for i in range(len(outcomes))]
    results = []
    for pushes, reached in outcomes:
        end = TARGET if reached else (0.2, 0.0, TARGET[2] - math.radians(30))
        steps = [StepRecord(2, (0.0, 0.0, 0.0), end) for _ in range(pushes)]
        record = TrialRecord((0.0, 0.0, 0.0), TARGET, end, steps, 1, region)
        results.append(TrialResult(record, Goal(*TARGET), reached, 'in the goal region' if reached else
                                   'stage 2 step limit 26 reached', 1.0,
                                   cause=CAUSE_NONE if reached else CAUSE_STEP_LIMIT))
    args = argparse.Namespace(seed=0, trials=len(outcomes), candidates=500, oracle_candidates=8,
                              models_dir=folder / 'no-models', objects=None, overrides={},
                              tolerance=region, tipping=heights)
    summary = evaluate.summarize('full', trials, results, args, 'fast', 60.0)
    evaluate.write_method(folder, trials, results, summary)


def test_the_section_pairs_the_regions_and_is_spliced_between_its_markers(tmp_path):
    doc = _script('precision_doc')
    runs = tmp_path / 'precision'
    _write(runs / 'region-5cm', [(10, True)] * 20)
    _write(runs / 'region-1cm', [(15, True)] * 18 + [(26, False)] * 2, region=(0.01, 3.0))
    section = doc.section(runs)
    assert section.startswith(doc.BEGIN) and section.rstrip().endswith(doc.END)
    row = next(x for x in section.splitlines() if x.startswith('| u_block |'))
    assert '| 1.00 [' in row and '| 0.90 [' in row and 'step limit 2' in row
    ratio = (18 * 15 + 2 * 26) / (20 * 10)
    assert f'| {ratio:.2f} [' in row                                     # pushes 1 cm / 5 cm, paired
    pair = next(x for x in section.splitlines() if x.startswith('| `region-1cm` | `region-5cm` |'))
    assert '| 20 | -0.10 [' in pair
    assert '1 cm / 3 deg' in section and '`tall-heights`' not in section   # runs that are absent: no row

    old = '# Results\n\nabove\n\n' + doc.BEGIN + '\nstale\n' + doc.END + '\n\n## below\n\ntext\n'
    sections = _script('doc_sections')
    new = sections.splice(old, section, 'precision')
    assert 'stale' not in new and new.count(doc.BEGIN) == 1
    assert new.startswith('# Results\n\nabove\n\n' + doc.BEGIN) and new.endswith(doc.END + '\n\n## below\n\ntext\n')
    assert sections.splice('# Results\n', section, 'precision') == '# Results\n\n' + section   # appended where it was missing
    assert sections.kept(new, 'precision') == section
    assert sections.kept(new, 'hardware') is None and sections.splice(new, 'x', 'hardware').endswith('\n\nx')


def test_results_doc_keeps_the_precision_section(tmp_path):
    doc = _script('precision_doc')
    eval_dir = tmp_path / 'eval'
    _write(eval_dir / 'full', [(6, True)] * 10)
    out = tmp_path / 'RESULTS.md'
    section = doc.BEGIN + '\n## Precise placement and tip-overs\n\nmeasured\n' + doc.END + '\n'
    out.write_text('# Results\n\nold text\n\n' + section)
    assert _script('results_doc').main(['--eval-dir', str(eval_dir), '--out', str(out)]) == 0
    text = out.read_text()
    assert 'old text' not in text and text.count(section) == 1


def test_the_pcom_error_sentence_gives_the_ppe_error_and_the_vcom_offset():
    doc = _script('precision_doc')
    runs = {'far-1cm-ppe': ({'library': 'far.yaml'}, [{'pcom_error_mm': 10.0}, {'pcom_error_mm': 20.0}]),
            'far-1cm-vcom': ({'library': 'far.yaml'}, [{'pcom_error_mm': None, 'pcom_offset': [0.03, 0.04]}]),
            'far-1cm-true': ({'library': 'far.yaml'}, [{'pcom_error_mm': None, 'pcom_offset': [0.03, 0.04]}])}
    sentence = doc.pcom_errors(runs)[0]
    assert '`far-1cm-ppe` 15.0 mm, `far-1cm-vcom` 50.0 mm (' in sentence and 'far-1cm-true' not in sentence
    assert doc.pcom_errors({}) == []
