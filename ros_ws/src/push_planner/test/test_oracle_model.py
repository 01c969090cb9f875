"""The oracle baselines: oracle-model re-scores the planner's own shortlist with the simulator,
oracle-stage1 ranks stage 1's lines by their simulated changes."""
import numpy as np
import pytest
import torch

from push_perception.geometry import mask_state
from push_planner.evaluation import oracle_model
from push_planner.evaluation.oracle_model import OracleModelPlanner, OracleStage1Planner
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


def _in_stage2(preset: str, candidates=None):
    """An oracle-model planner on an L shape whose goal is its own position turned by 1 rad (stage
    2 at once), with no world (the tests replace `simulated_changes`)."""
    torch.manual_seed(0)
    camera = top_camera()
    mask = polygon_mask(camera, place(L_SHAPE, 0.0, 0.0, 0.0))
    state = mask_state(mask, camera)
    oracle = OracleModelPlanner(CAP().eval(), TurningFde(), camera, preset_config(preset), None, candidates)
    return oracle, mask, state


def _recording(monkeypatch):
    """Replaces the simulator by a recorder: every push 'really' does nothing."""
    asked = []

    def simulated(world, starts, ends):
        asked.append((np.array(starts), np.array(ends)))
        return np.zeros((len(starts), 3))
    monkeypatch.setattr(oracle_model, 'simulated_changes', simulated)
    return asked


def test_the_paper_oracle_simulates_the_candidates_the_fde_ranks_best(monkeypatch):
    oracle, mask, state = _in_stage2('paper', 8)
    asked = _recording(monkeypatch)
    drawn = []
    project = oracle_model.project_candidates

    def recorded(*args, **kwargs):
        drawn.append(project(*args, **kwargs))
        return drawn[-1]
    monkeypatch.setattr(oracle_model, 'project_candidates', recorded)
    oracle.start(Goal(*state.vcom, 1.0), mask, state)
    d = oracle.decide(mask, state, state.vcom)
    assert d.stage == STAGE_ORIENT and len(asked) == 1 and len(drawn) == 1
    starts, ends, contacts, normals = drawn[0]
    assert len(ends) > 8 and len(asked[0][1]) == 8
    cost = change_cost(predict_changes(oracle.fde, ends, contacts, normals, state.vcom, state.vcom,
                                       state.area), d.subgoal, oracle.config.deg_per_cm)
    chosen = [int(np.flatnonzero((ends == e).all(axis=1))[0]) for e in asked[0][1]]
    assert max(cost[chosen]) <= np.sort(cost)[7] + 1e-12          # the FDE's 8 best, no others
    assert any((d.end == e).all() for e in asked[0][1])           # the push executed is one of them


def test_the_lookahead_oracle_searches_again_over_the_shortlist_with_the_true_changes(monkeypatch):
    """The search's 8 best first pushes are simulated and are the only roots of a second search,
    which takes the one whose true change reaches the goal (here the 8th: a full 1 rad turn),
    whatever the planner's model said of it."""
    oracle, mask, state = _in_stage2('full', 8)
    asked = []

    def simulated(world, starts, ends):
        asked.append(np.array(ends))
        out = np.zeros((len(starts), 3))
        out[-1, 2] = 1.0
        return out
    monkeypatch.setattr(oracle_model, 'simulated_changes', simulated)
    oracle.start(Goal(*state.vcom, 1.0), mask, state)
    d = oracle.decide(mask, state, state.vcom)
    assert d.stage == STAGE_ORIENT and len(asked) == 1 and len(asked[0]) == 8
    np.testing.assert_array_equal(d.end, asked[0][-1])
    assert d.predicted == pytest.approx([0.0, 0.0, 1.0])
    assert 'look-ahead' in d.reason and ', 1.0 pushes to go' in d.reason


def test_each_search_has_its_own_default_count():
    for preset, search in (('paper', 'subgoal'), ('full', 'lookahead')):
        oracle, _, _ = _in_stage2(preset)
        assert oracle.candidates == oracle_model.DEFAULT_CANDIDATES[search]
    assert oracle_model.DEFAULT_CANDIDATES['subgoal'] != oracle_model.DEFAULT_CANDIDATES['lookahead']
    assert oracle_model.candidates_per_decision('subgoal', 5) == 5


def test_oracle_candidates_must_be_positive():
    with pytest.raises(ValueError, match='positive'):
        _in_stage2('paper', 0)


def test_the_planner_the_node_runs_has_no_oracle_hooks():
    """The oracles are subclasses in the evaluation code: the node's TwoStagePlanner carries none
    of their state."""
    oracle, _, _ = _in_stage2('full')
    plain = TwoStagePlanner(CAP().eval(), TurningFde(), top_camera(), preset_config('full'))
    assert not {'world', 'candidates', 'rescore_roots', 'stage1_model'} & set(vars(plain))
    assert {'world', 'candidates'} <= set(vars(oracle))


SQUARE = np.array([[-0.035, -0.035], [0.035, -0.035], [0.035, 0.035], [-0.035, 0.035]])


@pytest.mark.parametrize('after', [0, 1])
def test_the_stage1_oracle_ranks_stage1s_lines_by_their_simulated_changes(monkeypatch, after):
    """Stage 1 ranks its lines by the simulated changes, by 'cost' (first push) and by the
    look-ahead (second push with stage1_lookahead_after=1) alike, and drops the lines the world
    refuses (NaN): only the line 5 mm to the right of the PCOM survives and is taken, though the
    FDE would prefer another one 15 cm out."""
    camera = top_camera()
    mask = polygon_mask(camera, place(SQUARE, 0.0, 0.0, 0.0))
    state = mask_state(mask, camera)
    asked = []

    def simulated(world, starts, ends):
        asked.append(len(starts))
        right = np.abs(starts[:, 1] - state.vcom[1] + 0.005) < 0.001
        return np.where(right[:, None], [[0.02, 0.0, 0.0]], np.nan)
    monkeypatch.setattr(oracle_model, 'simulated_changes', simulated)
    config = preset_config('full', push_memory=False, pcom_fit=False, stage1_choice='cost',
                           stage1_lateral_lines=2, stage1_lateral_offset=0.005, stage1_side_directions=0,
                           stage1_lookahead_after=after)
    planner = OracleStage1Planner(None, TurningFde(), camera, config, None)
    planner.start(Goal(state.vcom[0] + 0.15, state.vcom[1], 0.5), mask, state)
    decisions = [planner.decide(mask, state, state.vcom) for _ in range(2)]
    assert [d.start[1] - state.vcom[1] for d in decisions] == pytest.approx([-0.005] * 2, abs=0.001)
    assert decisions[0].predicted == pytest.approx([0.02, 0.0, 0.0])
    assert asked == [5, 5]          # lines 0, 5 and 10 mm to either side
