"""scripts/results_doc.py on synthetic evaluation folders with a known winner."""
import argparse
import importlib.util
import math
import pathlib

from push_planner.evaluation import evaluate
from push_planner.evaluation.metrics import StepRecord, TrialRecord
from push_planner.evaluation.trials import TrialResult, TrialSpec
from push_planner.planning.causes import CAUSE_NONE, CAUSE_STEP_LIMIT
from push_planner.planning.goal import Goal

REPO = pathlib.Path(__file__).resolve().parents[4]
TARGET = (0.2, 0.0, math.pi / 2)


def _results_doc():
    spec = importlib.util.spec_from_file_location('results_doc', REPO / 'scripts' / 'results_doc.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _trial(pushes: int, reached: bool, symmetry=1) -> TrialResult:
    """Stage 1 moves 20 cm; `pushes` stage-2 pushes turn by 90 deg (or end 30 deg short)."""
    yaw_end = TARGET[2] if reached else TARGET[2] - math.radians(30)
    poses = [(0.2, 0.0, yaw_end * k / pushes) for k in range(pushes + 1)]
    steps = [StepRecord(1, (0.0, 0.0, 0.0), poses[0])]
    steps += [StepRecord(2, a, b) for a, b in zip(poses, poses[1:])]
    record = TrialRecord((0.0, 0.0, 0.0), TARGET, poses[-1], steps, symmetry)
    reason = 'in the goal region after 9 pushes' if reached else 'stage 2 step limit 26 reached: ...'
    return TrialResult(record, Goal(*TARGET), reached, reason, 1.0,
                       cause=CAUSE_NONE if reached else CAUSE_STEP_LIMIT)


def _write(out: pathlib.Path, method: str, outcomes: list, name='u_block', symmetry=1):
    trials = [TrialSpec(0, name, i, i, (0.0, 0.0, 0.0), TARGET, (0.0, 0.0)) for i in range(len(outcomes))]
    results = [_trial(p, ok, symmetry) for p, ok in outcomes]
    args = argparse.Namespace(seed=0, trials=len(outcomes), candidates=500, oracle_candidates=8,
                              models_dir=out / 'no-models', objects=None, overrides={})
    summary = evaluate.summarize(method, trials, results, args, 'fast', 1.0)
    evaluate.write_method(out / method, trials, results, summary)


def test_the_document_judges_claims_on_paired_trials_and_skips_missing_methods(tmp_path):
    eval_dir = tmp_path / 'eval'
    _write(eval_dir, 'paper', [(12, i % 3 != 0) for i in range(40)])        # acc 0.65, 12 pushes
    _write(eval_dir, 'full', [(6, True) for _ in range(40)])                 # acc 1.0, 6 pushes
    _write(eval_dir, 'random', [(6, True) for _ in range(40)])               # ties with full
    _write(eval_dir / 'symmetric', 'full', [(3, True) for _ in range(20)], 'square', 4)
    _write(eval_dir / 'symmetric', 'paper', [(3, True) for _ in range(10)], 'disc', 'continuous')
    out = tmp_path / 'docs' / 'RESULTS.md'
    assert _results_doc().main(['--eval-dir', str(eval_dir), '--out', str(out)]) == 0
    doc = out.read_text()
    lines = doc.splitlines()
    claim = next(x for x in lines if x.startswith('| CAP samples') and '| full |' in x)
    assert '**not distinguishable**' in claim and '| 40 |' in claim
    unmeasured = next(x for x in lines if x.startswith('| CAP samples') and '| paper |' in x)
    header = next(x for x in lines if x.startswith('| claim |'))
    assert 'not measured' in unmeasured and unmeasured.count('|') == header.count('|')   # every column
    assert lines[lines.index(header) + 1].count('|') == header.count('|')
    row = next(x for x in lines if x.startswith('| **all** | 1.00 ['))      # full against paper
    assert '| confirmed |' in row and '0.50 [0.50, 0.50]' in row           # half the pushes
    causes = next(x for x in lines if x.startswith('| `paper` | u_block |') and '| 14 |' in x)
    assert causes.split('|')[4].strip() == '14'                             # all by step limit
    assert '## Symmetric objects' in doc and '| `full` | square | 4 | 20 |' in doc
    assert '`paper-oracle-model` against `paper`: not measured' in doc
    # The disc's 3 stage-2 pushes all came after its position was inside the goal region.
    assert '`paper`, disc: pushes after its position was first inside the goal region: mean 3.00, ' \
           'max 3, over 10 trials.' in doc
