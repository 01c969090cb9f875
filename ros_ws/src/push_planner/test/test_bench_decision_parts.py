"""bench_decision_parts times the parts of each decide() that returns a push, per stage."""
from collections import defaultdict

import numpy as np
import pytest
import torch

from push_planner.bench.bench_decision_parts import timed_parts
from push_planner.evaluation.evaluate import run_fast
from push_planner.evaluation.trials import make_trials
from push_planner.models.cap import CAP
from push_planner.models.fde import FDE
from push_planner.models.ppe import PPE
from push_planner.models.weights import save_model
from push_planner.planning import two_stage
from push_sim.objects import library_path, load_objects


@pytest.mark.timeout(240)
def test_parts_are_timed_per_pushing_decision_and_unwrapped_after(tmp_path):
    torch.manual_seed(0)
    for name, model in (('cap', CAP()), ('fde', FDE()), ('ppe', PPE())):
        save_model(model, tmp_path / f'{name}.pt', {}, {'note': 'untrained, for tests'}, {})
    specs = load_objects(library_path('novel'))[:1]
    originals = (two_stage.goal_errors, two_stage.TwoStagePlanner.decide)
    times = defaultdict(list)
    with timed_parts(times):
        results = run_fast('paper', make_trials(specs, 1, 0), specs, tmp_path, 40, 0, 48, 1, progress=False)
    assert (two_stage.goal_errors, two_stage.TwoStagePlanner.decide) == originals
    pushes = len(results[0].record.steps)           # executed pushes; a rejected one ends the trial
    decisions = sum(len(t) for (_, part), t in times.items() if part == 'decide')
    assert pushes > 0 and pushes <= decisions <= pushes + 1
    for stage in {stage for stage, _ in times}:
        decide = np.array(times[(stage, 'decide')])
        assert len(times[(stage, 'goal_errors')]) == len(decide)       # one per decision
        assert (np.array(times[(stage, 'goal_errors')]) < decide).all()
