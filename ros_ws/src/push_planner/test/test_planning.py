"""Planning logic without ROS: goals, the greedy push, sub-goals, the stage-2 choice, the planner."""
import math

import cv2
import numpy as np
import pytest
import torch

from push_perception.geometry import PUSHER_RADIUS, CameraModel, first_contacts, mask_state, relative_pose
from push_perception.transforms import yaw_from_quaternion
from push_planner.planning.causes import CAUSE_NO_CANDIDATE, CAUSE_NONE, CAUSE_OUT_OF_VIEW, CAUSE_STEP_LIMIT
from push_planner.planning.goal import (Goal, goal_errors, goal_mask, in_goal_region, truth_errors,
                                        validate_goal)
from push_planner.planning.greedy import greedy_push, greedy_variants
from push_planner.planning.limits import start_clearance
from push_planner.planning.costs import change_cost
from push_planner.planning.stage2 import choose_push, project_candidates, uniform_actions
from push_planner.planning.subgoal import bounded_change, make_subgoal
from push_planner.planning.two_stage import (OUTCOME_FAILED, OUTCOME_NONE, OUTCOME_SUCCEEDED, STAGE_DONE,
                                    STAGE_ORIENT, STAGE_TRANSLATE, PlannerConfig, TwoStagePlanner)

from synthetic_masks import K, place, polygon_mask, top_camera  # noqa: E402

torch.set_num_threads(1)
L_SHAPE = np.array([[0.0, 0.0], [0.08, 0.0], [0.08, 0.03], [0.03, 0.03], [0.03, 0.07], [0.0, 0.07]])
RECT = np.array([[-0.04, -0.025], [0.04, -0.025], [0.04, 0.025], [-0.04, 0.025]])
CLEARANCE = start_clearance(top_camera())


@pytest.fixture(scope='module')
def camera():
    return top_camera()


def line_distance(p, a, b):
    d = (b - a) / np.linalg.norm(b - a)
    r = p - a
    return abs(r[0] * d[1] - r[1] * d[0])


# ---- goals -----------------------------------------------------------------------------------
def test_goal_validation_names_the_reason():
    assert validate_goal(0.1, -0.2, 1.0) == ''
    assert "frame 'map'" in validate_goal(0.1, 0.1, 0.0, 'map')
    assert 'NaN' in validate_goal(float('nan'), 0.0, 0.0)
    assert 'NaN' in validate_goal(0.0, 0.0, float('inf'))
    assert 'outside the object workspace' in validate_goal(0.26, 0.0, 0.0)
    assert 'outside the object workspace' in validate_goal(0.0, -0.3, 0.0)


def test_truth_errors_measure_the_turn_from_the_pose_at_goal_time():
    goal = Goal(0.1, 0.0, math.radians(90))
    pos, yaw = truth_errors((0.0, 0.0, 3.0), (0.1, 0.03, 3.0 + math.radians(95)), goal)
    assert pos == pytest.approx(0.03) and yaw == pytest.approx(math.radians(5))
    _, wrapped = truth_errors((0.0, 0.0, 3.0), (0.1, 0.0, 3.0 + math.radians(90) - 2 * math.pi), goal)
    assert wrapped == pytest.approx(0.0, abs=1e-12)


def test_yaw_from_quaternion():
    for yaw in (-3.0, -0.5, 0.0, 1.2, 3.1):
        assert yaw_from_quaternion(0, 0, math.sin(yaw / 2), math.cos(yaw / 2)) == pytest.approx(yaw)
    assert yaw_from_quaternion(0, 0, 2 * math.sin(0.3), 2 * math.cos(0.3)) == pytest.approx(0.6)
    assert math.isnan(yaw_from_quaternion(0, 0, 0, 0))


def test_goal_mask_and_errors(camera):
    mask = polygon_mask(camera, place(L_SHAPE, -0.05, 0.02, 0.3))
    state = mask_state(mask, camera)
    goal = Goal(0.12, -0.06, 0.7)
    gmask = goal_mask(mask, state, camera, goal)
    gstate = mask_state(gmask, camera)
    np.testing.assert_allclose(gstate.vcom, goal.position, atol=0.0015)
    rel = relative_pose(mask, gmask, camera)
    assert rel.dyaw == pytest.approx(0.7, abs=math.radians(1.5))
    err = goal_errors(mask, state, gmask, goal, camera)
    assert err.position == pytest.approx(np.linalg.norm(goal.position - state.vcom))
    assert err.dyaw == pytest.approx(0.7, abs=math.radians(1.5)) and not err.ambiguous
    assert not in_goal_region(err, 0.05, math.radians(10))
    at_goal = goal_errors(gmask, gstate, gmask, goal, camera)
    assert at_goal.position < 0.002 and at_goal.orientation < math.radians(1)
    assert in_goal_region(at_goal, 0.05, math.radians(10))


# ---- stage 1 ---------------------------------------------------------------------------------
@pytest.mark.parametrize('seed', range(6))
def test_greedy_push_is_aimed_through_the_pcom(camera, seed):
    rng = np.random.default_rng(seed)
    poly = place(L_SHAPE - L_SHAPE.mean(0), *rng.uniform(-0.1, 0.1, 2), rng.uniform(-np.pi, np.pi))
    state = mask_state(polygon_mask(camera, poly), camera)
    pcom = state.vcom + rng.uniform(-0.01, 0.01, 2)
    goal = rng.uniform(-0.2, 0.2, 2)
    push = greedy_push(state, goal, pcom, clearance=CLEARANCE)
    assert push is not None and push.reason == '' and push.offset_deg == 0
    assert line_distance(pcom, push.start, push.end) < 0.001
    d = (push.end - push.start) / np.linalg.norm(push.end - push.start)
    np.testing.assert_allclose(d, (goal - state.vcom) / np.linalg.norm(goal - state.vcom), atol=1e-9)
    c = first_contacts(state.contour, state.normals, push.start[None], push.end[None])
    assert c.touch[0] and not c.start_overlaps[0]
    assert c.travel[0] == pytest.approx(0.02, abs=1e-6)             # starts 2 cm before contact
    assert np.linalg.norm(push.end - push.start) - c.travel[0] == pytest.approx(0.025, abs=1e-6)


def test_greedy_variants_run_on_the_turned_directions_beside_the_pcom(camera):
    """Each variant runs along unit(goal - VCOM) turned by its turn, on the line through the PCOM
    shifted sideways by its offset, turn by turn; a line that misses the object is left out."""
    state = mask_state(polygon_mask(camera, RECT), camera)
    pcom, goal = state.vcom + np.array([0.003, -0.002]), np.array([0.2, 0.05])
    turns = (0.0, 30.0, -45.0)
    pushes = greedy_variants(state, goal, pcom, [0.0, -0.01, 0.01, 0.5], clearance=CLEARANCE, turns_deg=turns)
    assert len(pushes) == 9                                       # the lines 0.5 m beside miss
    expected = [(turn, offset) for turn in turns for offset in (0.0, -0.01, 0.01)]
    for push, (turn, offset) in zip(pushes, expected):
        g = math.atan2(*(goal - state.vcom)[::-1]) + math.radians(turn)
        d = np.array([math.cos(g), math.sin(g)])
        np.testing.assert_allclose((push.end - push.start) / np.linalg.norm(push.end - push.start), d, atol=1e-9)
        assert float(np.dot(push.start - pcom, np.array([-d[1], d[0]]))) == pytest.approx(offset, abs=1e-9)
        assert push.offset_deg == turn
        c = first_contacts(state.contour, state.normals, push.start[None], push.end[None])
        assert c.touch[0] and not c.start_overlaps[0]


def test_greedy_push_falls_back_when_the_pcom_line_misses(camera):
    state = mask_state(polygon_mask(camera, RECT), camera)
    # A PCOM estimate far off the object: the line through it along +x misses the rectangle.
    push = greedy_push(state, (0.2, 0.0), (0.0, 0.05), clearance=CLEARANCE)
    assert push is not None and push.reason != ''
    c = first_contacts(state.contour, state.normals, push.start[None], push.end[None])
    assert c.touch[0] and push.end[0] > push.start[0]
    assert greedy_push(state, (0.2, 0.0), (0.0, 0.05), workspace=0.01, clearance=CLEARANCE) is None


def test_greedy_push_stays_in_the_workspace(camera):
    state = mask_state(polygon_mask(camera, place(RECT, 0.24, 0.0, 0.0)), camera)
    push = greedy_push(state, (-0.2, 0.0), state.vcom, clearance=CLEARANCE)               # pushes from the +x side
    assert push is not None
    assert np.all(np.abs(np.concatenate([push.start, push.end])) <= 0.35)


# ---- sub-goals -------------------------------------------------------------------------------
@pytest.mark.parametrize('change', [(0.1, -0.05, 2.0), (-0.003, 0.001, -0.1), (0.0, 0.0, -3.0),
                                    (0.015, 0.015, 0.26)])
def test_subgoal_respects_its_bounds(change):
    max_t, max_r = 0.02, math.radians(15)
    dx, dy, dyaw = bounded_change(*change, max_t, max_r)
    assert math.hypot(dx, dy) <= max_t + 1e-12 and abs(dyaw) <= max_r + 1e-12
    if math.hypot(*change[:2]) > 0:
        assert math.atan2(dy, dx) == pytest.approx(math.atan2(change[1], change[0]))
    if math.hypot(*change[:2]) <= max_t:
        assert (dx, dy) == pytest.approx(change[:2])
    if abs(change[2]) <= max_r:
        assert dyaw == pytest.approx(change[2])
    else:
        assert abs(dyaw) == pytest.approx(max_r) and np.sign(dyaw) == np.sign(change[2])


def test_subgoal_mask_is_the_current_mask_moved_by_the_bounded_change(camera):
    mask = polygon_mask(camera, place(L_SHAPE, 0.0, 0.0, 0.2))
    sub = make_subgoal(mask, camera, 0.1, 0.0, 1.0, 0.02, math.radians(15))
    assert sub.change == pytest.approx([0.02, 0.0, math.radians(15)])
    rel = relative_pose(mask, sub.mask, camera)
    assert (rel.dx, rel.dy) == pytest.approx((0.02, 0.0), abs=0.0015)
    assert rel.dyaw == pytest.approx(math.radians(15), abs=math.radians(1.5))


# ---- stage 2 ---------------------------------------------------------------------------------
class RecordingFde(torch.nn.Module):
    """A fake FDE: random predictions, remembering its inputs and outputs."""

    def __init__(self, seed=0):
        super().__init__()
        self.gen = torch.Generator().manual_seed(seed)
        self.calls = []

    def forward(self, feats):
        out = torch.randn(len(feats), 3, generator=self.gen) * torch.tensor([0.02, 0.02, 0.3])
        self.calls.append((feats.clone(), out.clone()))
        return out


class FixedCap:
    """A fake CAP returning given actions relative to the VCOM."""

    def __init__(self, actions):
        self.actions = np.asarray(actions, float)
        self.seen = None

    def sample(self, crop, goal_crop, pcom_rel, n, generator=None):
        self.seen = (crop, goal_crop, np.asarray(pcom_rel))
        return np.resize(self.actions, (n, 4))


def test_change_cost_weighs_deg_per_cm_and_wraps_yaw():
    cost = change_cost(np.array([[0.01, 0, 0], [0, 0, math.radians(10)], [0, 0, 2 * math.pi]]),
                       [0, 0, 0], deg_per_cm=10.0)
    assert cost == pytest.approx([1e-4, 1e-4, 0.0], abs=1e-12)
    assert change_cost(np.array([[0, 0, math.radians(10)]]), [0, 0, 0], 20.0)[0] == pytest.approx(0.25e-4)


def test_stage2_picks_the_candidate_closest_to_the_required_change(camera):
    mask = polygon_mask(camera, place(L_SHAPE, -0.03, 0.01, 0.5))
    state = mask_state(mask, camera)
    fde = RecordingFde()
    required = np.array([0.01, -0.005, 0.2])
    pcom = state.vcom + (0.004, -0.002)
    choice = choose_push(None, fde, camera, mask, state, mask, required, pcom, n=300,
                         source='uniform', rng=np.random.default_rng(0), clearance=CLEARANCE)
    feats, pred = fde.calls[-1]
    assert choice.valid == len(feats) > 100 and choice.sampled == 300
    cost = ((pred[:, :2] - torch.tensor(required[:2])) ** 2).sum(1) \
        + ((pred[:, 2] - required[2]) * 0.01 / math.radians(10)) ** 2
    best = int(torch.argmin(cost))
    np.testing.assert_allclose(choice.predicted, pred[best].numpy(), atol=1e-6)
    np.testing.assert_allclose(choice.end - state.vcom, feats[best, :2].numpy(), atol=1e-6)
    np.testing.assert_allclose(feats[:, 8:10].numpy(), np.tile(pcom - state.vcom, (len(feats), 1)), atol=1e-6)
    assert choice.cost == pytest.approx(float(cost[best]), rel=1e-4)


def test_stage2_reprojects_cap_samples_and_drops_bad_ones(camera):
    mask = polygon_mask(camera, RECT)
    state = mask_state(mask, camera)
    actions = [[-0.08, 0.0, -0.07, 0.0],        # from -x toward +x, short: re-projected to 2.5 cm beyond contact
               [0.0, 0.0, 0.05, 0.0],           # starts inside the object: moved out along its line
               [-0.08, 0.1, -0.07, 0.1],        # passes beside the object: dropped
               [-0.5, 0.0, -0.4, 0.0],          # starts outside the driver workspace: moved in
               [0.0, -0.1, 0.0, -0.09]]         # from -y toward +y
    cap = FixedCap(actions)
    starts, ends, contacts, normals = project_candidates(
        state, state.vcom + cap.actions[:, :2], cap.actions[:, 2:] - cap.actions[:, :2], clearance=CLEARANCE)
    assert len(starts) == 4
    c = first_contacts(state.contour, state.normals, starts, ends)
    assert np.all(c.touch & ~c.start_overlaps)
    np.testing.assert_allclose(c.travel, 0.02, atol=1e-9)                  # starts 2 cm before contact
    np.testing.assert_allclose(np.linalg.norm(ends - starts, axis=1) - c.travel, 0.025, atol=1e-9)
    np.testing.assert_allclose(contacts, c.point, atol=1e-9)
    directions = (ends - starts) / np.linalg.norm(ends - starts, axis=1, keepdims=True)
    np.testing.assert_allclose(directions, [[1, 0], [1, 0], [1, 0], [0, 1]], atol=1e-9)
    choice = choose_push(cap, RecordingFde(), camera, mask, state, mask, [0.01, 0, 0], state.vcom, n=5, clearance=CLEARANCE)
    assert choice.valid == 4 and cap.seen[0].shape == (64, 64) and cap.seen[1].shape == (64, 64)
    none = choose_push(FixedCap(actions[2:3]), RecordingFde(), camera, mask, state, mask,
                       [0.01, 0, 0], state.vcom, n=1, clearance=CLEARANCE)
    assert none.start is None and 'none of 1 cap candidates' in none.reason
    planner = TwoStagePlanner(FixedCap(actions[2:3]), RecordingFde(), camera, PlannerConfig(candidates=1))
    planner.start(Goal(*state.vcom, 0.5), mask, state)                  # stage 2 at once, no candidate
    d = planner.decide(mask, state, state.vcom)
    assert d.done and d.outcome == OUTCOME_FAILED and d.cause == CAUSE_NO_CANDIDATE, d.reason


def test_stage2_drops_grazing_pushes_and_keeps_starts_clear(camera):
    state = mask_state(polygon_mask(camera, RECT), camera)
    top = RECT[:, 1].max()
    # Onto the top face at 8 deg from it, clear of its corner (grazing: -d.n = 0.14), and straight
    # down onto it.
    graze = np.array([math.cos(math.radians(8)), -math.sin(math.radians(8))])
    starts = np.array([[0.02, top] - 0.1 * graze, [0.0, top + 0.05]])
    dirs = np.array([graze, [0.0, -1.0]])
    kept = project_candidates(state, starts, dirs, clearance=CLEARANCE)
    assert len(kept[0]) == 1
    np.testing.assert_allclose((kept[1][0] - kept[0][0]) / np.linalg.norm(kept[1][0] - kept[0][0]), [0, -1],
                               atol=1e-9)
    gap = np.sqrt(((kept[0][:, None] - state.contour[None]) ** 2).sum(-1)).min()
    assert gap >= 0.012


def test_goal_errors_take_the_smaller_turn_of_a_symmetric_shape(camera):
    mask = polygon_mask(camera, RECT)
    state = mask_state(mask, camera)
    goal = Goal(*state.vcom, math.radians(7))
    err = goal_errors(mask, state, goal_mask(mask, state, camera, goal), goal, camera)
    assert err.ambiguous and math.degrees(err.dyaw) == pytest.approx(7, abs=2)


def test_planner_stops_inside_the_goal_region_by_its_margins(camera):
    mask = polygon_mask(camera, RECT)
    state = mask_state(mask, camera)
    cfg = PlannerConfig(candidates=5, stop_margin=0.01, stop_margin_deg=2.0)
    for yaw_deg, done in ((9.0, False), (7.0, True)):
        planner = TwoStagePlanner(FixedCap([[-0.08, 0.0, -0.07, 0.0]]), RecordingFde(), camera, cfg)
        planner.start(Goal(*state.vcom, math.radians(yaw_deg)), mask, state)
        assert planner.decide(mask, state, state.vcom).done is done, yaw_deg


def test_uniform_actions_aim_across_the_object(camera):
    state = mask_state(polygon_mask(camera, place(L_SHAPE, 0.05, 0.05, 1.0)), camera)
    starts, dirs = uniform_actions(state, 200, np.random.default_rng(1))
    kept = project_candidates(state, starts, dirs, clearance=CLEARANCE)[0]
    assert len(kept) > 150


# ---- the planner -----------------------------------------------------------------------------
class ConstantFde(torch.nn.Module):
    def forward(self, feats):
        return torch.zeros(len(feats), 3)


def test_planner_stages_and_outcomes(camera):
    cfg = PlannerConfig(candidates=50, candidate_source='uniform', stage1_max_steps=2, stage2_max_steps=2)
    planner = TwoStagePlanner(None, ConstantFde(), camera, cfg)
    mask = polygon_mask(camera, place(L_SHAPE - L_SHAPE.mean(0), 0.0, 0.0, 0.0))
    state = mask_state(mask, camera)
    vx, vy = state.vcom
    planner.start(Goal(vx + 0.15, vy, 0.6), mask, state)
    d = planner.decide(mask, state, state.vcom)
    assert (d.stage, d.step, d.done, d.outcome) == (STAGE_TRANSLATE, 1, False, OUTCOME_NONE)
    assert d.position_error == pytest.approx(0.15, abs=0.002)
    assert d.end[0] > d.start[0]
    planner.decide(mask, state, state.vcom)
    d = planner.decide(mask, state, state.vcom)                      # stage-1 limit: on to stage 2
    assert d.stage == STAGE_ORIENT and 'stage 1 step limit' in d.reason and d.step == 1
    assert d.subgoal == pytest.approx([0.02, 0.0, math.radians(15)], abs=0.002)
    planner.decide(mask, state, state.vcom)
    d = planner.decide(mask, state, state.vcom)
    assert d.done and d.outcome == OUTCOME_FAILED and 'stage 2 step limit 2' in d.reason
    assert d.cause == CAUSE_STEP_LIMIT
    assert d.stage == STAGE_DONE and planner.total_steps == 4

    planner.start(Goal(vx + 0.01, vy, 0.6), mask, state)                 # near: straight to stage 2
    d = planner.decide(mask, state, state.vcom)
    assert d.stage == STAGE_ORIENT and d.step == 1
    planner.start(Goal(vx + 0.03, vy, 0.05), mask, state)                # inside the goal region
    d = planner.decide(mask, state, state.vcom)
    assert d.done and d.outcome == OUTCOME_SUCCEEDED and d.start is None and d.cause == CAUSE_NONE
    planner.start(Goal(0.1, 0.0, 0.0), mask, state)
    lost = mask_state(np.zeros_like(mask), camera)
    d = planner.decide(np.zeros_like(mask), lost, state.vcom)
    assert d.done and d.outcome == OUTCOME_FAILED and 'lost the object' in d.reason
    assert d.cause == CAUSE_OUT_OF_VIEW
    with pytest.raises(RuntimeError):
        planner.decide(mask, state, state.vcom)
    with pytest.raises(ValueError, match='no object'):
        planner.start(Goal(0.1, 0.0, 0.0), np.zeros_like(mask), lost)


def test_planner_config_is_checked(camera):
    with pytest.raises(ValueError, match='candidate_source'):
        TwoStagePlanner(None, None, camera, PlannerConfig(candidate_source='magic'))
    with pytest.raises(ValueError, match='stage1_tolerance'):
        PlannerConfig(stage1_tolerance=-0.01).check()
    with pytest.raises(ValueError, match='candidates'):
        PlannerConfig(candidates=0).check()
    with pytest.raises(ValueError, match='must head toward the goal'):
        PlannerConfig(stage1_side_directions_deg=30.0, stage1_side_directions=3).check()
    with pytest.raises(ValueError, match='stage1_side_directions must be non-negative'):
        PlannerConfig(stage1_side_directions=-1).check()
    with pytest.raises(ValueError, match='lookahead_push_rotation_deg must be positive'):
        PlannerConfig(lookahead_push_rotation_deg=0.0).check()
