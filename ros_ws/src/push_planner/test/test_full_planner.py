"""The full planner's parts without ROS: symmetry, yaw tracking, limits, the look-ahead search."""
import math

import cv2
import numpy as np
import pytest
import torch

from push_perception.geometry import CameraModel, MaskState, mask_state
from push_planner.planning.causes import CAUSE_TIPPED_OVER
from push_planner.planning.goal import Goal
from push_planner.planning.limits import footprint_in_view, pixel_footprint, start_clearance, view_box
from push_planner.planning.lookahead import SearchConfig, _expand, _Nodes, cost_to_go, search
from push_planner.planning.orientation import CONTINUOUS, YawTracker, symmetric_error, symmetry_order
from push_planner.planning.presets import PRESETS, preset_config
from push_planner.planning.stage2 import in_workspace, project_candidates, reproject, uniform_actions
from push_planner.planning.two_stage import OUTCOME_FAILED, OUTCOME_SUCCEEDED, STAGE_TRANSLATE, TwoStagePlanner

from synthetic_masks import K, place, polygon_mask, prism_mask, top_camera  # noqa: E402

torch.set_num_threads(1)
BOX = np.array([[-0.06, -0.02], [0.06, -0.02], [0.06, 0.02], [-0.06, 0.02]])
SQUARE = np.array([[-0.035, -0.035], [0.035, -0.035], [0.035, 0.035], [-0.035, 0.035]])
L_SHAPE = np.array([[0.0, 0.0], [0.08, 0.0], [0.08, 0.03], [0.03, 0.03], [0.03, 0.07], [0.0, 0.07]])
DISC = np.array([[0.04 * math.cos(a), 0.04 * math.sin(a)] for a in np.linspace(0, 2 * math.pi, 64, endpoint=False)])
HALF_DISC = np.array([[0.035 * math.cos(a), 0.035 * math.sin(a)] for a in np.linspace(math.pi / 2, 1.5 * math.pi, 33)])
THIN_BAR = np.array([[-0.07, -0.0125], [0.07, -0.0125], [0.07, 0.0125], [-0.07, 0.0125]])


@pytest.fixture(scope='module')
def camera():
    return top_camera()


TRAPEZOID = np.array([[-0.045, -0.025], [0.045, -0.025], [0.04, 0.025], [-0.04, 0.025]])   # near-symmetric


@pytest.mark.parametrize('poly, orders', [(BOX, {2}), (SQUARE, {2, 4}), (DISC, {CONTINUOUS}),
                                          (L_SHAPE, {1}), (TRAPEZOID, {1})])
def test_symmetry_order_from_the_mask(camera, poly, orders):
    """A square may read as order 2 (a pixel more on one side), a near-symmetric shape never as 2."""
    for pose in ((0.02, -0.03, 0.0), (0.1, 0.05, 0.5), (-0.15, 0.12, 2.0)):
        state = mask_state(polygon_mask(camera, place(poly, *pose)), camera)
        assert symmetry_order(state) in orders


@pytest.mark.parametrize('poly, height, order', [(DISC, 0.05, CONTINUOUS), (SQUARE, 0.035, 4)])
def test_symmetry_order_sees_through_the_parallax_of_a_tall_object(camera, poly, height, order):
    """Off-centre, a prism's top face shows beside its bottom one, so a 5 cm tall disc looks like a
    short stadium (order 2) and a 3.5 cm square like a rectangle; corrected for the camera's parallax, not."""
    for pose in ((0.2, 0.1, 0.3), (0.0, -0.24, 0.3), (-0.18, -0.18, 0.3)):
        state = mask_state(prism_mask(camera, place(poly, *pose), height), camera)
        assert symmetry_order(state) == 2
        assert symmetry_order(state, camera) == order


def test_symmetric_error_is_the_smallest_equivalent_turn():
    assert symmetric_error(math.radians(170), 2) == pytest.approx(math.radians(-10))
    assert symmetric_error(math.radians(100), 4) == pytest.approx(math.radians(10))
    assert symmetric_error(math.radians(100), 1) == pytest.approx(math.radians(100))
    assert symmetric_error(2.5, CONTINUOUS) == 0.0


@pytest.mark.parametrize('order', [CONTINUOUS, 1, 2, 3, 4, 7])
def test_symmetric_error_of_an_array_is_that_of_each_element(order):
    errors = np.concatenate([np.random.default_rng(order).uniform(-9.0, 9.0, 300),
                             np.pi * np.arange(-4, 5) / max(order, 1)])     # on period boundaries
    out = symmetric_error(errors, order)
    assert isinstance(out, np.ndarray) and out.shape == errors.shape
    np.testing.assert_array_equal(out, [symmetric_error(e, order) for e in errors])


def test_yaw_tracker_follows_a_box_past_its_symmetric_match(camera):
    """Turned 20 deg per step to 200 deg: the tracker keeps the true yaw, never the 180-deg twin."""
    first = polygon_mask(camera, place(BOX, 0.0, 0.0, 0.0))
    tracker = YawTracker(camera, first, order=1)        # tracked as asymmetric: no modulo
    for k in range(1, 11):
        yaw = tracker.update(polygon_mask(camera, place(BOX, 0.01 * k, -0.005 * k, math.radians(20 * k))))
        assert yaw == pytest.approx(math.radians(20 * k), abs=math.radians(1.5))
    assert tracker.error_to(math.radians(210)) == pytest.approx(math.radians(10), abs=math.radians(1.5))


def test_yaw_tracker_finds_an_object_turned_past_its_window(camera):
    """One push spun the L by 120 deg, the prediction said 0: nothing in the 45-deg window fits,
    so the tracker searches every angle (and keeps tracking from there)."""
    tracker = YawTracker(camera, polygon_mask(camera, place(L_SHAPE, 0.0, 0.0, 0.0)), order=1)
    assert tracker.update(polygon_mask(camera, place(L_SHAPE, 0.03, 0.01, math.radians(120)))) == \
        pytest.approx(math.radians(120), abs=math.radians(1.5))
    assert tracker.overlap > 0.85
    assert tracker.update(polygon_mask(camera, place(L_SHAPE, 0.04, 0.0, math.radians(140)))) == \
        pytest.approx(math.radians(140), abs=math.radians(1.5))


def test_a_disc_needs_no_turn(camera):
    tracker = YawTracker(camera, polygon_mask(camera, place(DISC, 0, 0, 0)), CONTINUOUS)
    assert tracker.error_to(2.0) == 0.0


def test_clearance_comes_from_the_pixel_size(camera):
    pixel = (1.5 - 0.02) / 500.0                 # camera 1.5 m above the 2 cm table plane, f = 500 px
    assert pixel_footprint(camera) == pytest.approx(pixel, rel=1e-3)
    assert start_clearance(camera) == pytest.approx(0.005 + 0.001 + 2 * pixel, rel=1e-3)
    finer = CameraModel(K * np.array([[2, 1, 1], [1, 2, 1], [1, 1, 1]]), 256, 256, (0.0, 0.0, 1.5),
                        (1.0, 0.0, 0.0, 0.0))
    assert start_clearance(finer) == pytest.approx(0.005 + 0.001 + pixel, rel=1e-3)


def test_thin_bar_starts_keep_the_clearance(camera):
    """Every surviving candidate on a 2.5 cm bar starts outside the true outline by the clearance."""
    poly = place(THIN_BAR, 0.05, 0.02, 0.4)
    state = mask_state(polygon_mask(camera, poly), camera)
    starts, dirs = uniform_actions(state, 400, np.random.default_rng(0))
    kept = project_candidates(state, starts, dirs, clearance=start_clearance(camera))[0]
    assert len(kept) > 100
    edges = np.stack([poly, np.roll(poly, -1, axis=0)], 1)
    for p in kept:
        a, b = edges[:, 0], edges[:, 1]
        t = np.clip(((p - a) * (b - a)).sum(1) / ((b - a) ** 2).sum(1), 0, 1)
        gap = np.linalg.norm(a + t[:, None] * (b - a) - p, axis=1).min()
        assert gap >= 0.005 + 0.001 + 0.003          # pusher + driver margin + a pixel of mask error


def test_view_box_and_goal_refusal(camera):
    box = view_box(camera)
    half = 1.48 * 127.5 / 500.0                  # the 256-px image seen on the table plane
    assert box[0] == pytest.approx(-half, abs=1e-6) and box[1] == pytest.approx(half, abs=1e-6)
    assert footprint_in_view((0.0, 0.0), 0.05, box) and not footprint_in_view((0.36, 0.0), 0.05, box)
    far_camera = CameraModel(K, 256, 256, (0.0, 0.0, 0.6), (1.0, 0.0, 0.0, 0.0))    # a 0.3 m view
    planner = TwoStagePlanner(None, None, far_camera, preset_config('paper'))
    mask = polygon_mask(far_camera, place(SQUARE, 0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match='outside the camera view'):
        planner.start(Goal(0.13, 0.0, 0.0), mask)
    planner.start(Goal(0.05, 0.0, 0.0), mask)
    assert planner.stage == STAGE_TRANSLATE


def test_expanded_pushes_are_those_of_the_rolled_contour(camera):
    """The look-ahead re-projects a depth's pushes onto the root's contour and moves them into each
    node's pose; re-projecting the moved samples onto the explicitly turned and shifted contour
    must give the same pushes."""
    state = mask_state(polygon_mask(camera, place(L_SHAPE, 0.02, -0.03, 0.4)), camera)
    clearance = start_clearance(camera)
    yaw, vcom = np.array([math.pi / 3, -2.0]), state.vcom + np.array([[0.05, -0.02], [-0.04, 0.06]])
    nodes = _Nodes(yaw, vcom, vcom + 0.01, np.zeros((2, 3)), np.zeros(2, int))
    rows, ends, contacts, normals = _expand(state, nodes, 40, np.random.default_rng(3), 0.025, clearance)
    assert set(rows) == {0, 1} and len(rows) > 40
    starts, dirs = uniform_actions(state, 80, np.random.default_rng(3))
    got = 0
    for k in range(2):
        c, s = math.cos(yaw[k]), math.sin(yaw[k])
        R = np.array([[c, -s], [s, c]])
        moved = MaskState(True, '', 1, vcom[k], area=state.area,
                          contour=(state.contour - state.vcom) @ R.T + vcom[k], normals=state.normals @ R.T)
        part = slice(40 * k, 40 * (k + 1))
        s_k, e_k, c_k, n_k, kept = reproject(moved, (starts[part] - state.vcom) @ R.T + vcom[k],
                                             dirs[part] @ R.T, 0.025, clearance=clearance)
        kept &= in_workspace(s_k, e_k)
        np.testing.assert_allclose(ends[rows == k], e_k[kept], atol=1e-9)
        np.testing.assert_allclose(contacts[rows == k], c_k[kept], atol=1e-9)
        np.testing.assert_allclose(normals[rows == k], n_k[kept], atol=1e-9)
        got += int(kept.sum())
    assert got == len(rows)


def test_cost_to_go_counts_pushes_beyond_the_target():
    cfg = SearchConfig(per_push_translation=0.01, per_push_rotation_deg=10.0, target_position=0.02,
                       target_orientation_deg=5.0)
    h = cost_to_go(np.array([[0.01, 0.0, 0.0], [0.05, 0.0, 0.0], [0.0, 0.0, math.radians(25)],
                             [0.05, 0.0, math.radians(25)]]), cfg)
    np.testing.assert_allclose(h, [0.0, 3.0, 2.0, math.hypot(3.0, 2.0)])


class TranslatingFde(torch.nn.Module):
    """A fake FDE: every push moves the object 2 cm along its direction (end - contact), no turn."""

    def forward(self, feats):
        d = feats[:, 0:2] - feats[:, 2:4]
        d = d / d.norm(dim=1, keepdim=True).clamp_min(1e-9) * 0.02
        return torch.cat([d, torch.zeros(len(d), 1)], 1)


def _square_and_roots(camera, seed: int):
    """A square at the origin, the start clearance, a generator and 200 uniform root pushes."""
    state = mask_state(polygon_mask(camera, place(SQUARE, 0.0, 0.0, 0.0)), camera)
    clearance = start_clearance(camera)
    rng = np.random.default_rng(seed)
    starts, dirs = uniform_actions(state, 200, rng)
    return state, clearance, rng, project_candidates(state, starts, dirs, clearance=clearance)


def test_search_prefers_the_push_toward_the_goal(camera):
    state, clearance, rng, roots = _square_and_roots(camera, 0)
    goal = state.vcom + (0.08, 0.0)
    result, predicted = search(TranslatingFde(), state, state.vcom, goal, 0.0, 4, roots, SearchConfig(),
                               view_box(camera), rng, clearance)
    assert result.index >= 0 and result.evaluated > len(roots[0])
    assert predicted[result.index, 0] > 0.018                     # its first push heads for +x
    assert result.value == 3.0                                    # 8 cm in three 2-cm pushes (target 2.5 cm)
    near = view_box(camera)
    tight = (near[0], float(state.vcom[0]) + 0.045, near[2], near[3])  # no room to move +x in view
    blocked, predicted = search(TranslatingFde(), state, state.vcom, goal, 0.0, 4, roots, SearchConfig(),
                                tight, rng, clearance)
    assert blocked.index < 0 or predicted[blocked.index, 0] < 0.018


def test_search_breaks_ties_by_the_first_push_progress(camera):
    """5 cm to go in 2-cm pushes: many first pushes reach the target in two; the one that heads
    straight for the goal wins the tie, not the first candidate drawn."""
    state, clearance, rng, roots = _square_and_roots(camera, 1)
    goal = state.vcom + (0.05, 0.0)
    result, predicted = search(TranslatingFde(), state, state.vcom, goal, 0.0, 4, roots, SearchConfig(depth=2),
                               view_box(camera), rng, clearance)
    assert result.value == 2.0
    left = np.hypot(*(goal - state.vcom - predicted[:, :2]).T)
    assert left[result.index] == pytest.approx(left.min())
    assert np.sum(left < left[result.index] + 1e-9) < 0.2 * len(left)   # it was a real choice


def started_planner(camera, poly, fde, distance: float, yaw: float, **overrides):
    """(planner, mask, mask state): the full planner started on `poly` (placed at the origin)
    toward a goal `distance` along +x turned by `yaw`; overrides: preset fields (no push memory)."""
    mask = polygon_mask(camera, place(poly, 0.0, 0.0, 0.0))
    state = mask_state(mask, camera)
    planner = TwoStagePlanner(None, fde, camera, preset_config('full', **{'push_memory': False, **overrides}))
    planner.start(Goal(state.vcom[0] + distance, state.vcom[1], yaw), mask, state)
    return planner, mask, state


def first_stage1_push(camera, poly, fde, distance: float, yaw: float, **overrides):
    """(decision, mask state) of the full planner's first push of `poly` (`started_planner`)."""
    planner, mask, state = started_planner(camera, poly, fde, distance, yaw, **overrides)
    d = planner.decide(mask, state, state.vcom)
    assert d.stage == STAGE_TRANSLATE, d.reason
    return d, state


class TurningFde(torch.nn.Module):
    """A fake FDE: every push moves the object 2 cm along itself and turns it by 10 rad per metre
    that its line passes beside the PCOM, so the farther line always looks better for a turn."""

    def forward(self, feats):
        d = feats[:, 0:2] - feats[:, 2:4]
        d = d / d.norm(dim=1, keepdim=True).clamp_min(1e-9)
        c = feats[:, 2:4] - feats[:, 8:10]
        return torch.cat([d * 0.02, (10.0 * (d[:, 0] * c[:, 1] - d[:, 1] * c[:, 0]))[:, None]], 1)


@pytest.mark.parametrize('min_incidence, expected', [(0.5, 0.03), (0.0, 0.04)])
def test_stage1_drops_lines_that_graze_the_contour(camera, min_incidence, expected):
    """Pushed from its round side, a half disc of radius 3.5 cm meets the lines 40 mm beside its
    centre at cos < 0.5 (grazing, with the 5 mm pusher): by default stage 1 takes the 30 mm line
    for the turn it needs, never those (lines toward the goal only: no side directions)."""
    d, state = first_stage1_push(camera, HALF_DISC, TurningFde(), 0.15, 1.5,
                                 stage1_min_incidence=min_incidence, stage1_side_directions=0)
    assert d.end[0] > d.start[0]
    assert d.start[1] - state.vcom[1] == pytest.approx(expected, abs=0.002), d.reason


def test_presets_differ_only_in_the_new_fields():
    paper, full = preset_config('paper'), preset_config('full')
    assert paper.stage2_search == 'subgoal' and not paper.track_yaw
    assert full.stage2_search == 'lookahead' and full.track_yaw and set(PRESETS) == {'paper', 'full'}
    with pytest.raises(ValueError, match='planner must be one of'):
        preset_config('best')


class PivotFde(torch.nn.Module):
    """A fake FDE: a push turns the object by 10 rad per metre that its line passes beside the PCOM
    (counter-clockwise for a line to the left of it) and moves it along the push by 2 cm less that
    offset: turning costs translation."""

    def forward(self, feats):
        d = feats[:, 0:2] - feats[:, 2:4]
        d = d / d.norm(dim=1, keepdim=True).clamp_min(1e-9)
        c = feats[:, 2:4] - feats[:, 8:10]                          # contact - PCOM
        offset = d[:, 0] * c[:, 1] - d[:, 1] * c[:, 0]
        return torch.cat([d * (0.02 - offset.abs())[:, None], (10.0 * offset)[:, None]], 1)


@pytest.mark.parametrize('choice, lines_far, lines_near', [('cost', 0.0, 0.01), ('turn', 0.01, 0.01)])
def test_stage1_turns_where_the_cost_to_go_says_it_pays(camera, choice, lines_far, lines_near):
    """A turn of 0.5 rad left: 'cost' translates on the central line far from the goal and takes
    the line 10 mm to the left (turning counter-clockwise) 5 cm from it; 'turn' takes that line
    both times, whatever it costs in translation."""
    for distance, expected in ((0.15, lines_far), (0.05, lines_near)):
        d, state = first_stage1_push(camera, SQUARE, PivotFde(), distance, 0.5, stage1_choice=choice,
                                     stage1_lateral_lines=2, stage1_lateral_offset=0.005,
                                     stage1_side_directions=0)
        assert d.end[0] > d.start[0]
        assert d.start[1] - state.vcom[1] == pytest.approx(expected, abs=0.001), (distance, d.reason)


def test_stage1_lookahead_ranks_the_lines_by_the_sequences_they_start(camera):
    """The same turn left, 'lookahead': 15 cm out the best three-push sequence starts on the 5 mm
    line, a small turn the right way that the one-push 'cost' choice does not take (the pushes
    after it turn the rest), and 5 cm out the 10 mm line, as 'cost' does (the yaw at its full weight
    15 cm out too: stage1_yaw_distance 0)."""
    for distance, expected in ((0.15, 0.005), (0.05, 0.01)):
        d, state = first_stage1_push(camera, SQUARE, PivotFde(), distance, 0.5, stage1_choice='lookahead',
                                     stage1_lateral_lines=2, stage1_lateral_offset=0.005,
                                     stage1_side_directions=0, stage1_yaw_distance=0.0)
        assert d.end[0] > d.start[0] and d.stage == STAGE_TRANSLATE
        assert d.start[1] - state.vcom[1] == pytest.approx(expected, abs=0.001), (distance, d.reason)


@pytest.mark.parametrize('after, expected', [(0, (0.0, 0.0)), (1, (0.0, 0.005))])
def test_stage1_ranks_by_the_lookahead_from_stage1_lookahead_after_pushes_on(camera, after, expected):
    """15 cm out with 0.5 rad left, 'cost' takes the central line and the look-ahead the 5 mm one
    (above): with stage1_lookahead_after=1 the first push is cost's and the second the
    look-ahead's; with 0 both are cost's (stage1_yaw_distance 0, as above)."""
    planner, mask, state = started_planner(camera, SQUARE, PivotFde(), 0.15, 0.5, pcom_fit=False,
                                           stage1_choice='cost', stage1_lateral_lines=2,
                                           stage1_lateral_offset=0.005, stage1_side_directions=0,
                                           stage1_lookahead_after=after, stage1_yaw_distance=0.0)
    decisions = [planner.decide(mask, state, state.vcom) for _ in range(2)]
    assert [d.stage for d in decisions] == [STAGE_TRANSLATE] * 2
    assert [d.start[1] - state.vcom[1] for d in decisions] == pytest.approx(expected, abs=0.001)


def test_the_cost_to_go_counts_the_yaw_by_lookahead_push_rotation_deg(camera):
    """5 cm from the goal with 0.5 rad left, stage 1 takes the turning line (above); when the
    cost-to-go counts 90 deg of yaw error as one push, the turn is worth little and it translates."""
    d, state = first_stage1_push(camera, SQUARE, PivotFde(), 0.05, 0.5, stage1_choice='cost',
                                 stage1_lateral_lines=2, stage1_lateral_offset=0.005,
                                 stage1_side_directions=0, lookahead_push_rotation_deg=90.0)
    assert d.start[1] - state.vcom[1] == pytest.approx(0.0, abs=0.001), d.reason


@pytest.mark.parametrize('yaw_distance, expected', [(0.0, 0.01), (0.05, 0.01), (0.005, 0.0)])
def test_stage1_weighs_the_yaw_less_farther_than_stage1_yaw_distance(camera, yaw_distance, expected):
    """5 cm from the goal with 0.5 rad left, stage 1 takes the turning line 10 mm to the left
    (above), also with stage1_yaw_distance 5 cm (weight 1); with 5 mm the yaw weighs a tenth, as
    if 80 deg of it were one push, and it translates on the central line."""
    d, state = first_stage1_push(camera, SQUARE, PivotFde(), 0.05, 0.5, stage1_choice='cost',
                                 stage1_lateral_lines=2, stage1_lateral_offset=0.005,
                                 stage1_side_directions=0, stage1_yaw_distance=yaw_distance)
    assert d.start[1] - state.vcom[1] == pytest.approx(expected, abs=0.001), d.reason


class DriftFde(torch.nn.Module):
    """A fake FDE: every push moves the object 2 cm along its direction turned 30 deg clockwise
    (an object that slides off to the right of the pusher) and does not turn it."""

    def forward(self, feats):
        d = feats[:, 0:2] - feats[:, 2:4]
        d = d / d.norm(dim=1, keepdim=True).clamp_min(1e-9)
        c, s = math.cos(math.radians(-30)), math.sin(math.radians(-30))
        moved = torch.stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1]], 1)
        return torch.cat([0.02 * moved, torch.zeros(len(feats), 1)], 1)


@pytest.mark.parametrize('side_deg, expected_deg', [(0.0, 0.0), (15.0, 30.0), (30.0, 30.0)])
def test_stage1_aims_beside_the_goal_where_the_model_says_the_object_drifts(camera, side_deg, expected_deg):
    """With side directions (here +-15, +-30 deg or +-30, +-60 deg), stage 1 pushes 30 deg to the
    left of the goal, where the drifting object moves straight at it; without them, at the goal."""
    d, _ = first_stage1_push(camera, SQUARE, DriftFde(), 0.15, 0.0, stage1_side_directions_deg=side_deg,
                             stage1_side_directions=2)
    angle = math.degrees(math.atan2(d.end[1] - d.start[1], d.end[0] - d.start[0]))
    assert angle == pytest.approx(expected_deg, abs=0.01), d.reason


@pytest.mark.parametrize('poly, goal_deg, note', [(BOX, 180.0, '(180 deg from the goal yaw itself)'),
                                                 (BOX, 3.0, None), (L_SHAPE, 3.0, None)])
def test_a_goal_reached_only_modulo_the_symmetry_says_so(camera, poly, goal_deg, note):
    """At the goal position with the goal yaw 180 deg away, the box (order 2) is in the goal
    region and the reason says how far the goal yaw itself is; 3 deg away, the box and the L
    block (order 1) are there with no such note."""
    planner, mask, state = started_planner(camera, poly, PivotFde(), 0.0, math.radians(goal_deg))
    d = planner.decide(mask, state, state.vcom)
    assert d.done and d.outcome == OUTCOME_SUCCEEDED, d.reason
    assert d.reason.startswith('in the goal region after 0 pushes')
    assert (note in d.reason) if note else ('modulo' not in d.reason), d.reason


def test_an_outline_that_no_longer_matches_the_first_mask_ends_the_episode(camera):
    """The L block turned by 20 deg and moved is still the L block: the planner pushes on. A mask
    whose outline matches the first one at no turn (here a square; in the simulator an object
    tipped onto its edge) ends the episode FAILED instead of being judged against the goal."""
    mask = polygon_mask(camera, place(L_SHAPE, 0.0, 0.0, 0.0))
    state = mask_state(mask, camera)
    for later, ends in ((L_SHAPE, False), (SQUARE, True)):
        planner = TwoStagePlanner(None, PivotFde(), camera, preset_config('full', push_memory=False))
        planner.start(Goal(state.vcom[0] + 0.15, state.vcom[1], 0.5), mask, state)
        planner.decide(mask, state, state.vcom)
        moved = polygon_mask(camera, place(later, 0.02, 0.01, math.radians(20)))
        moved_state = mask_state(moved, camera)
        d = planner.decide(moved, moved_state, moved_state.vcom)
        assert d.done == ends, d.reason
        if ends:
            assert d.outcome == OUTCOME_FAILED and 'no longer matches the first mask' in d.reason
            assert d.cause == CAUSE_TIPPED_OVER           # the failure taxonomy's 'tipped over'


class ShapeFde(torch.nn.Module):
    """An FDE that also reads outline samples (as models/shape_fde does)."""
    shape_samples = 8


def test_the_planner_refuses_an_fde_that_reads_the_outline(camera):
    with pytest.raises(ValueError, match='8 outline samples'):
        TwoStagePlanner(None, ShapeFde(), camera, preset_config('full'))
