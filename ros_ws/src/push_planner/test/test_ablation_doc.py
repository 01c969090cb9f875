"""docs/ABLATIONS.md's generator: each variant paired with `full` on the same trials."""
import importlib.util
import json
import pathlib

REPO = pathlib.Path(__file__).resolve().parents[4]


def _ablation_doc():
    spec = importlib.util.spec_from_file_location('ablation_doc', REPO / 'scripts' / 'ablation_doc.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _variant(folder: pathlib.Path, method: str, overrides: dict, outcomes: list, stage2: list,
             models_dir: str = 'models') -> None:
    folder.mkdir(parents=True)
    rows = [{'object': 'box', 'trial': i, 'success': ok, 'stage1_steps': 5, 'stage2_steps': n}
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
             [True] * (n - 10) + [False] * 10, [4] * n)          # 10 fewer successes, 2 more pushes each
    _variant(tmp_path / 'depth-4', 'full', {'lookahead_depth': 4}, [True] * n, [2] * n)
    _variant(tmp_path / 'paper-fde', 'full', {}, [True] * n, [3] * n, models_dir='out/paper-fde-models')
    _variant(tmp_path / 'ad-hoc', 'full', {'lookahead_beam': 8}, [True] * n, [2] * n)
    doc = _ablation_doc().document(tmp_path)
    rows = [line.split('`')[1] for line in doc.splitlines() if line.startswith('| `')]
    assert rows == ['no-push-memory', 'depth-4', 'paper-fde', 'ad-hoc']     # named order, then the rest
    memory = next(line for line in doc.splitlines() if line.startswith('| `no-push-memory`'))
    cells = [c.strip() for c in memory.strip('|').split('|')]
    assert cells[1] == '`push_memory=false`' and cells[3] == str(n)
    assert cells[4].startswith('-0.25') and cells[5] == '0 / 10' and cells[6].startswith('+2.00')
    assert cells[8] == 'refuted' and cells[9] == 'refuted'            # worse than full on both
    same = next(line for line in doc.splitlines() if line.startswith('| `depth-4`'))
    assert same.rstrip(' |').endswith('not distinguishable | not distinguishable')
    weights = next(line for line in doc.splitlines() if line.startswith('| `paper-fde`'))
    assert weights.split('|')[2].strip() == 'weights `out/paper-fde-models`'   # other weights, same fields
    assert '`paper`' not in doc                                       # only the variants that ran
