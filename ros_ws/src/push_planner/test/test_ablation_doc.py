"""docs/ABLATIONS.md's generator: each variant paired with `full` on the same trials."""
import importlib.util
import json
import math
import pathlib

REPO = pathlib.Path(__file__).resolve().parents[4]


def _ablation_doc():
    spec = importlib.util.spec_from_file_location('ablation_doc', REPO / 'scripts' / 'ablation_doc.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _variant(folder: pathlib.Path, method: str, overrides: dict, outcomes: list, stage2: list,
             models_dir: str = 'models', handover_deg: float = 20.0) -> None:
    """A variant's files; its trials' stage 2 begins handover_deg from the target yaw (a turn of
    360 - handover_deg deg for an order-2 object: the same error) or, without stage 2, ends there."""
    folder.mkdir(parents=True)
    rows = [{'object': 'box', 'trial': i, 'success': ok, 'stage1_steps': 5, 'stage2_steps': n,
             'symmetry': 1 + i % 2, 'target': [0.0, 0.0, 0.5],
             'final': [0.0, 0.0, 0.5 + math.radians(handover_deg) * (-1) ** i],
             'steps': [{'stage': 1, 'before': [0.1, 0.0, 3.0]}]
                      + [{'stage': 2, 'before': [0.0, 0.0, 0.5 + math.radians(handover_deg + 180 * (i % 2))]}] * n}
            for i, (ok, n) in enumerate(zip(outcomes, stage2))]
    (folder / 'trials.jsonl').write_text('\n'.join(json.dumps(r) for r in rows) + '\n')
    (folder / 'results.json').write_text(json.dumps({
        'method': method, 'planner_overrides': overrides, 'trials_per_object': len(rows), 'seed': 3,
        'models_dir': models_dir,
        'overall': {'acc': sum(outcomes) / len(rows)}}))


def test_variants_are_paired_with_full_on_the_same_trials(tmp_path):
    n = 40
    _variant(tmp_path / 'full', 'full', {}, [True] * n, [2] * n)
    _variant(tmp_path / 'no-push-memory', 'full', {'push_memory': False},
             [True] * (n - 10) + [False] * 10, [4] * n, handover_deg=30.0)   # 10 fewer successes, 2 more
                                                                 # pushes each, stage 2 begins 10 deg farther
    _variant(tmp_path / 'no-stage-2', 'full', {'lookahead_beam': 2}, [True] * n, [0] * n, handover_deg=5.0)
    _variant(tmp_path / 'depth-4', 'full', {'lookahead_depth': 4}, [True] * n, [2] * n)
    _variant(tmp_path / 'paper-fde', 'full', {}, [True] * n, [3] * n, models_dir='out/paper-fde-models')
    _variant(tmp_path / 'ad-hoc', 'full', {'lookahead_beam': 8}, [True] * n, [2] * n)
    doc = _ablation_doc().document(tmp_path)
    rows = [line.split('`')[1] for line in doc.splitlines() if line.startswith('| `')]
    assert rows == ['no-push-memory', 'depth-4', 'paper-fde', 'ad-hoc', 'no-stage-2']   # named order, then the rest
    memory = next(line for line in doc.splitlines() if line.startswith('| `no-push-memory`'))
    cells = [c.strip() for c in memory.strip('|').split('|')]
    assert cells[1] == '`push_memory=false`' and cells[3] == str(n)
    assert cells[4].startswith('-0.25') and cells[5] == '0 / 10' and cells[6].startswith('+2.00')
    assert cells[7].startswith('+2.00') and cells[8] == '+10.0 [+10.0, +10.0]'
    assert cells[9] == 'refuted' and cells[10] == 'refuted'           # worse than full on both
    ended = next(line for line in doc.splitlines() if line.startswith('| `no-stage-2`'))
    assert ended.split('|')[9].strip() == '-15.0 [-15.0, -15.0]'      # the final yaw, no stage 2
    same = next(line for line in doc.splitlines() if line.startswith('| `depth-4`'))
    assert same.rstrip(' |').endswith('not distinguishable | not distinguishable')
    weights = next(line for line in doc.splitlines() if line.startswith('| `paper-fde`'))
    assert weights.split('|')[2].strip() == 'weights `out/paper-fde-models`'   # other weights, same fields
    assert '`paper`' not in doc                                       # only the variants that ran
