"""The evaluator end to end in-process: untrained models, one small object, fast path. The runs
that several tests only read (`full_run`, `paper_run`) are made once per module."""
import json
import math

import pytest
import torch

from push_planner.models.cap import CAP
from push_planner.evaluation.evaluate import main
from push_planner.evaluation.failures import CAUSES
from push_planner.evaluation.journal import read_trials
from push_planner.evaluation.methods import METHODS
from push_planner.models.fde import FDE
from push_planner.models.ppe import PPE
from push_planner.models.weights import save_model

BOX = """objects:
  - name: box
    shape: polygon
    vertices: [[0.0, 0.0], [0.08, 0.0], [0.08, 0.05], [0.0, 0.05]]
    height: 0.04
    mass: 0.3
    friction: 0.5
    pcom: random
"""
DISC = """objects:
  - {name: disc, shape: circle, radius: 0.04, height: 0.03, mass: 0.3, friction: 0.5,
     pcom: random, symmetry: continuous}
"""
DESIGN_STATS = {'mean', 'std', 'max', 'min'}
# Short episodes (an untrained planner runs into the step limits) where a test is not about them.
QUICK = ('--set', 'stage1_max_steps=3', '--set', 'stage2_max_steps=3')
pytestmark = pytest.mark.slow


@pytest.fixture(scope='module')
def setup(tmp_path_factory):
    """The models and object files; each test writes its runs into a folder of its own here."""
    folder = tmp_path_factory.mktemp('eval_cli')
    torch.manual_seed(0)
    for name, model in (('cap', CAP()), ('fde', FDE()), ('ppe', PPE())):
        save_model(model, folder / 'models' / f'{name}.pt', {}, {'note': 'untrained, for tests'}, {})
    (folder / 'box.yaml').write_text(BOX)
    (folder / 'disc.yaml').write_text(DISC)
    return folder


def _run(tmp_path, *extra, objects='box.yaml'):
    return main(['--objects', str(tmp_path / objects), '--models-dir', str(tmp_path / 'models'),
                 '--candidates', '40', '--quiet', *extra])


@pytest.fixture(scope='module')
def full_run(setup):
    """The folder of `--trials 2 --method full` (the default method; QUICK)."""
    out = setup / 'full'
    assert _run(setup, '--trials', '2', '--out', str(out), '--method', 'full', *QUICK) == 0
    return out


@pytest.fixture(scope='module')
def paper_run(setup):
    """The folder of `--trials 2 --method paper` (QUICK)."""
    out = setup / 'paper'
    assert _run(setup, '--trials', '2', '--out', str(out), '--method', 'paper', *QUICK) == 0
    return out


@pytest.mark.timeout(240)
def test_evaluate_writes_results_in_the_design_shape(setup, full_run):
    out = full_run
    res = json.loads((out / 'results.json').read_text())
    assert res['method'] == 'full' and res['seed'] == 0 and res['models_trained'] is False
    assert set(res['definitions']) >= {'rotation_effort', 'translation_effort'}
    obj = res['objects']['box']
    assert obj['trials'] == 2
    for key in ('rotation_effort', 'translation_effort', 'stage2_steps'):
        assert set(obj[key]) >= DESIGN_STATS
    assert set(obj['effort_readings']) == {'removed', 'path', 'removed-all'}
    assert len(obj['success_vs_stage2_steps']) == 27
    lines = read_trials(out)
    assert [t['trial'] for t in lines] == [0, 1]
    for t in lines:
        assert t['stage2_steps'] <= 26 and len(t['steps']) == t['stage1_steps'] + t['stage2_steps']
        assert t['steps'][0]['before'] == t['initial'] and t['steps'][-1]['after'] == t['final']
    assert obj['stage2_steps']['max'] == max(t['stage2_steps'] for t in lines)
    # Success and acc from ground truth: the final true pose within 5 cm and 10 deg of the target.
    for t in lines:
        pos = math.hypot(t['final'][0] - t['target'][0], t['final'][1] - t['target'][1])
        yaw = abs(math.remainder(t['final'][2] - t['target'][2], 2 * math.pi))
        assert t['final_position_error'] == pytest.approx(pos, abs=1e-9)
        assert t['final_orientation_error'] == pytest.approx(yaw, abs=1e-9)
        assert t['success'] == (pos <= 0.05 and yaw <= math.radians(10))
    assert obj['acc'] == sum(t['success'] for t in lines) / 2
    assert '| box |' in (out / 'results.md').read_text()
    # One cause per failed trial (none for a success), counted per object.
    for t in lines:
        assert (t['cause'] is None) == t['success'] and (t['cause'] is None or t['cause'] in CAUSES)
    assert list(obj['failures']) == list(CAUSES)
    assert sum(obj['failures'].values()) == sum(not t['success'] for t in lines)
    iv = obj['intervals']
    assert iv['acc']['n'] == 2 and iv['acc']['low'] <= obj['acc'] <= iv['acc']['high']
    assert iv['stage2_steps']['mean'] == pytest.approx(obj['stage2_steps']['mean'])
    assert set(iv['removed']) == set(iv['path']) == {'rotation_effort', 'translation_effort'}
    # Reproducible: the same seed gives the same trials and outcomes.
    again = setup / 'again'
    assert _run(setup, '--trials', '1', '--out', str(again), '--method', 'full', *QUICK) == 0
    first = json.loads((again / 'trials.jsonl').read_text().splitlines()[0])
    assert first['final'] == lines[0]['final'] and first['goal'] == lines[0]['goal']


@pytest.mark.timeout(240)
def test_evaluate_all_methods_share_trials_and_write_a_summary(setup):
    out = setup / 'all'
    assert _run(setup, '--trials', '1', '--out', str(out), '--method', 'all',
                '--oracle-candidates', '8', *QUICK) == 0
    summary = json.loads((out / 'summary.json').read_text())
    assert set(summary) == set(METHODS)
    goals = {m: json.loads((out / m / 'trials.jsonl').read_text())['goal'] for m in summary}
    assert len({json.dumps(g) for g in goals.values()}) == 1          # identical trials
    oracle = json.loads((out / 'oracle-model' / 'trials.jsonl').read_text())
    assert oracle['pcom_error_mm'] is not None
    assert '| oracle-model | box |' in (out / 'summary.md').read_text()


def test_evaluate_refuses_missing_models_and_ros_only_methods(setup, capsys):
    assert main(['--models-dir', str(setup / 'nowhere'), '--quiet']) == 1
    assert 'cannot load weights' in capsys.readouterr().err
    assert _run(setup, '--via-ros', '--method', 'oracle-model') == 1
    assert 'cannot run through the node graph' in capsys.readouterr().err


@pytest.mark.timeout(240)
def test_a_disc_is_scored_without_its_orientation(setup):
    out = setup / 'disc'
    assert _run(setup, '--trials', '1', '--out', str(out), *QUICK, objects='disc.yaml') == 0
    trial = json.loads((out / 'trials.jsonl').read_text())
    assert trial['symmetry'] == 'continuous' and trial['final_orientation_error'] == 0.0
    assert trial['success'] == (trial['final_position_error'] <= 0.05)
    assert json.loads((out / 'results.json').read_text())['objects']['disc']['symmetry'] == 'continuous'


def _without_timing(path) -> list[dict]:
    """trials.jsonl without its wall times (the only fields that differ between equal runs)."""
    lines = [json.loads(line) for line in path.read_text().splitlines()]
    for line in lines:
        line.pop('seconds')
        for step in line['steps']:
            step.pop('planning_time')
    return lines


@pytest.mark.timeout(240)
def test_a_stopped_run_resumes_from_its_journal_with_the_same_trials(setup, full_run):
    from push_planner.evaluation.journal import NAME, TrialJournal, result_from_json, trial_key
    from push_planner.evaluation.evaluate import dumps, journal_settings, parse_args, trial_json
    from push_planner.evaluation.trials import make_trials
    from push_sim.objects import load_objects
    full = full_run
    assert not (full / NAME).exists()                   # removed once trials.jsonl is written
    first = json.loads((full / 'trials.jsonl').read_text().splitlines()[0])
    specs = load_objects(setup / 'box.yaml')
    trials = make_trials(specs, 2, 0)
    assert json.loads(dumps(trial_json(trials[0], result_from_json(first)))) == first   # lossless
    resumed = setup / 'resumed'
    args = parse_args(['--trials', '2', '--models-dir', str(setup / 'models'), '--candidates', '40', *QUICK])
    TrialJournal(resumed, journal_settings('full', trials, args)).append(first)
    assert trial_key(first) == trial_key(trials[0])
    assert _run(setup, '--trials', '2', '--out', str(resumed), *QUICK) == 0
    lines = [json.loads(line) for line in (resumed / 'trials.jsonl').read_text().splitlines()]
    assert lines[0]['seconds'] == first['seconds']      # taken from the journal, not run again
    assert _without_timing(resumed / 'trials.jsonl') == _without_timing(full / 'trials.jsonl')


@pytest.mark.timeout(240)
def test_several_methods_in_one_pool_give_the_trials_of_separate_runs(setup, paper_run):
    """One worker pool, trials queued method after method: each method's trials are those of a
    run of its own; the oracle-model method runs the first --oracle-trials of the same trials."""
    shared = setup / 'shared'
    assert _run(setup, '--trials', '2', '--oracle-trials', '1', '--workers', '2', '--out', str(shared),
                '--method', 'paper-oracle-model,paper', '--oracle-candidates', '4', *QUICK) == 0
    assert _run(setup, '--trials', '1', '--out', str(setup / 'oracle'), '--method', 'paper-oracle-model',
                '--oracle-candidates', '4', *QUICK) == 0
    assert _without_timing(shared / 'paper' / 'trials.jsonl') == _without_timing(paper_run / 'trials.jsonl')
    assert (_without_timing(shared / 'paper-oracle-model' / 'trials.jsonl')
            == _without_timing(setup / 'oracle' / 'trials.jsonl'))
    results = {m: json.loads((shared / m / 'results.json').read_text()) for m in ('paper', 'paper-oracle-model')}
    assert results['paper']['trials_per_object'] == 2 and results['paper-oracle-model']['trials_per_object'] == 1
    assert all(r['wall_time_s'] > 0 for r in results.values())
    assert set(json.loads((shared / 'summary.json').read_text())) == set(results)
    assert results['paper-oracle-model']['oracle_candidates'] == 4
    assert results['paper']['oracle_candidates'] is None
    with pytest.raises(SystemExit):
        _run(setup, '--method', 'paper-oracle-model', '--oracle-candidates', '0')
    with pytest.raises(SystemExit):
        _run(setup, '--method', 'paper,nonsense')
    with pytest.raises(SystemExit):
        _run(setup, '--method', 'paper,paper')


@pytest.mark.timeout(240)
def test_set_overrides_the_preset_so_full_without_its_additions_is_paper(setup, paper_run):
    off = ['stage2_search=subgoal', 'track_yaw=false', 'stage1_lateral_offset=0', 'push_memory=false',
           'lookahead_uniform_roots=0']
    assert _run(setup, '--trials', '2', '--method', 'full', '--out', str(setup / 'off'), *QUICK,
                *[a for item in off for a in ('--set', item)]) == 0
    assert _without_timing(setup / 'off' / 'trials.jsonl') == _without_timing(paper_run / 'trials.jsonl')
    results = json.loads((setup / 'off' / 'results.json').read_text())
    assert results['planner_overrides']['stage2_search'] == 'subgoal'
    for bad in ('nonsense=1', 'track_yaw=maybe', 'lookahead_depth=two', 'seed=3', 'lookahead_depth=0'):
        with pytest.raises(SystemExit):
            _run(setup, '--method', 'full', '--set', bad)


@pytest.mark.ray
@pytest.mark.timeout(240)
def test_ray_backend_gives_the_local_trials_bit_for_bit(setup, full_run, ray_instance):
    local, ray = full_run, setup / 'ray'
    assert _run(setup, '--trials', '2', '--out', str(ray), '--backend', 'ray', '--workers', '1', *QUICK) == 0
    assert _without_timing(ray / 'trials.jsonl') == _without_timing(local / 'trials.jsonl')
    for name in ('results.json',):
        a, b = (json.loads((d / name).read_text()) for d in (local, ray))
        a.pop('wall_time_s'), b.pop('wall_time_s')
        assert a['objects']['box']['acc'] == b['objects']['box']['acc']


@pytest.mark.timeout(240)
def test_recorded_trials_are_bags_that_render(setup):
    from push_planner.demo.render_bag import main as render_bag
    from push_planner.evaluation.trial_bag import should_record
    from push_planner.recording.bag import summary
    out, bags = setup / 'recorded', setup / 'bags'
    assert _run(setup, '--trials', '1', '--out', str(out), '--record', 'all', str(bags), *QUICK) == 0
    line = json.loads((out / 'trials.jsonl').read_text())
    bag = bags / 'full' / 'box_000'
    topics = summary(bag)
    pushes = line['stage1_steps'] + line['stage2_steps']
    assert topics['/push/command'][1] == topics['/push/result'][1] >= pushes
    assert topics['/push/mask'][1] == topics['/push/object_state'][1] == topics['/sim/object_pose'][1]
    assert topics['/push/goal'] == ('geometry_msgs/msg/PoseStamped', 1)
    assert render_bag([str(bag), '--out', str(setup / 'render' / 'box')]) == 0
    assert (setup / 'render' / 'box.gif').exists()
    assert _run(setup, '--trials', '1', '--out', str(out), '--record', 'all', str(bags), *QUICK) == 0  # replaced
    assert [should_record(m, ok) for m in ('failed', 'all', None) for ok in (True, False)] == [
        False, True, True, True, False, False]
    with pytest.raises(SystemExit):
        _run(setup, '--record', 'some', str(bags))
