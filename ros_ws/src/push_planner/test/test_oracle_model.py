"""The oracle-model baselines re-score the planner's own shortlist with the simulator."""
import numpy as np
import pytest
import torch

from push_perception.geometry import mask_state
from push_planner.evaluation import oracle_model
from push_planner.evaluation.oracle_model import OracleModelPlanner
from push_planner.models.cap import CAP
from push_planner.planning.costs import change_cost
from push_planner.planning.goal import Goal
from push_planner.planning.presets import preset_config
from push_planner.planning.stage2 import predict_changes
from push_planner.planning.two_stage import STAGE_ORIENT, TwoStagePlanner

from synthetic_masks import place, polygon_mask, top_camera  # noqa: E402

torch.set_num_threads(1)
L_SHAPE = np.array([[0.0, 0.0], [0.08, 0.0], [0.08, 0.03], [0.03, 0.03], [0.03, 0.07], [0.0, 0.07]])


class TurningFde(torch.nn.Module):
    """A fake FDE: 1 cm along the push, and a turn by how far its line passes beside the PCOM."""

    def forward(self, feats):
        d = feats[:, 0:2] - feats[:, 2:4]
        d = d / d.norm(dim=1, keepdim=True).clamp_min(1e-9)
        c = feats[:, 2:4] - feats[:, 8:10]
        return torch.cat([d * 0.01, (10.0 * (d[:, 0] * c[:, 1] - d[:, 1] * c[:, 0]))[:, None]], 1)


def _in_stage2(preset: str):
    """A planner on an L shape whose goal is its own position turned by 1 rad (stage 2 at once)."""
    torch.manual_seed(0)
    camera = top_camera()
    mask = polygon_mask(camera, place(L_SHAPE, 0.0, 0.0, 0.0))
    state = mask_state(mask, camera)
    planner = TwoStagePlanner(CAP().eval(), TurningFde(), camera, preset_config(preset))
    return planner, mask, state


def _recording(monkeypatch):
    """Replaces the simulator by a recorder: every push 'really' does nothing."""
    asked = []

    def simulated(world, starts, ends):
        asked.append((np.array(starts), np.array(ends)))
        return np.zeros((len(starts), 3))
    monkeypatch.setattr(oracle_model, 'simulated_changes', simulated)
    return asked


def test_the_paper_oracle_simulates_the_candidates_the_fde_ranks_best(monkeypatch):
    planner, mask, state = _in_stage2('paper')
    asked = _recording(monkeypatch)
    drawn = []
    project = oracle_model.project_candidates

    def recorded(*args, **kwargs):
        drawn.append(project(*args, **kwargs))
        return drawn[-1]
    monkeypatch.setattr(oracle_model, 'project_candidates', recorded)
    oracle = OracleModelPlanner(planner, world=None, candidates=8)
    oracle.start(Goal(*state.vcom, 1.0), mask, state)
    d = oracle.decide(mask, state, state.vcom)
    assert d.stage == STAGE_ORIENT and len(asked) == 1 and len(drawn) == 1
    starts, ends, contacts, normals = drawn[0]
    assert len(ends) > 8 and len(asked[0][1]) == 8
    cost = change_cost(predict_changes(planner.fde, ends, contacts, normals, state.vcom, state.vcom,
                                       state.area), d.subgoal, planner.config.deg_per_cm)
    chosen = [int(np.flatnonzero((ends == e).all(axis=1))[0]) for e in asked[0][1]]
    assert max(cost[chosen]) <= np.sort(cost)[7] + 1e-12          # the FDE's 8 best, no others
    assert any((d.end == e).all() for e in asked[0][1])           # the push executed is one of them


def test_the_lookahead_oracle_rescores_the_search_shortlist(monkeypatch):
    planner, mask, state = _in_stage2('full')
    asked = _recording(monkeypatch)
    oracle = OracleModelPlanner(planner, world=None, candidates=8)
    assert planner.rescore_roots is not None and planner.rescore_roots[1] == 8
    oracle.start(Goal(*state.vcom, 1.0), mask, state)
    d = oracle.decide(mask, state, state.vcom)
    assert d.stage == STAGE_ORIENT and len(asked) == 1 and len(asked[0][1]) == 8
    assert any((d.end == e).all() for e in asked[0][1])


def test_each_search_has_its_own_default_count():
    for preset, search in (('paper', 'subgoal'), ('full', 'lookahead')):
        planner, _, _ = _in_stage2(preset)
        oracle = OracleModelPlanner(planner, world=None)
        assert oracle.candidates == oracle_model.DEFAULT_CANDIDATES[search]
    assert oracle_model.DEFAULT_CANDIDATES['subgoal'] != oracle_model.DEFAULT_CANDIDATES['lookahead']
    assert oracle_model.candidates_per_decision('subgoal', 5) == 5


def test_oracle_candidates_must_be_positive():
    planner, _, _ = _in_stage2('paper')
    with pytest.raises(ValueError, match='positive'):
        OracleModelPlanner(planner, world=None, candidates=0)
