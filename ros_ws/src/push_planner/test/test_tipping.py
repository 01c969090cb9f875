"""The tipping check (planning/tipping.py) and the planner's use of it, without ROS."""
import math

import numpy as np
import pytest
import torch

from push_perception.geometry import mask_state
from push_planner.planning.causes import CAUSE_NO_CANDIDATE
from push_planner.planning.goal import Goal
from push_planner.planning.two_stage import OUTCOME_FAILED, PlannerConfig, TwoStagePlanner
from push_planner.planning.tipping import (CONTACT_SHARE, PUSHER_LOWER_END, TipModel, footprint_views,
                                           height_problem, levers, pcom_disc, safe_pushes, steady)

from synthetic_masks import polygon_mask, top_camera  # noqa: E402

# a plate on edge: 10 cm long (x), 1 cm thick (y), CCW
PLATE = np.array([[-0.05, -0.005], [0.05, -0.005], [0.05, 0.005], [-0.05, 0.005]])
torch.set_num_threads(1)


def test_lever_is_the_distance_to_the_footprint_boundary_along_the_push():
    lever = levers(PLATE, (0.0, 0.0), np.array([[1.0, 0.0], [0.0, 1.0], [0.0, -2.0], [-1.0, 0.0]]))
    assert lever == pytest.approx([0.05, 0.005, 0.005, 0.05])
    off = levers(PLATE, (0.03, 0.0), np.array([[1.0, 0.0], [-1.0, 0.0], [1.0, 1.0]]))
    assert off == pytest.approx([0.02, 0.08, 0.005 * math.sqrt(2)])


def test_lever_uses_the_convex_hull_and_is_zero_outside_it():
    u = np.array([[-0.05, -0.04], [0.05, -0.04], [0.05, 0.04], [0.02, 0.04], [0.02, -0.01],
                  [-0.02, -0.01], [-0.02, 0.04], [-0.05, 0.04]])        # a U: the notch does not count
    assert levers(u, (0.0, 0.0), np.array([[0.0, 1.0]])) == pytest.approx([0.04])
    assert levers(PLATE, (0.0, 0.02), np.array([[1.0, 0.0]])) == pytest.approx([0.0])


def test_contact_height_is_a_share_of_the_contact_line():
    m = TipModel(0.10, friction=0.5, margin=0.005)
    assert m.contact_height == pytest.approx(PUSHER_LOWER_END + CONTACT_SHARE * (0.10 - PUSHER_LOWER_END))
    assert m.required_lever == pytest.approx(0.5 * m.contact_height + 0.005)
    assert TipModel(0.001).contact_height == pytest.approx(PUSHER_LOWER_END)   # below the pusher: its end
    assert not TipModel(0.0).known


def test_the_defaults_keep_low_objects_pushable_and_refuse_thin_tall_ones():
    """The calibrated rule (module docstring): a 4 cm tall object needs a lever of about 1.3 cm;
    a 10 cm tall plate 1 cm thick is safe to push along, never across or at 20 deg from it."""
    low = TipModel(0.04)
    assert 0.012 < low.required_lever < 0.014
    square = np.array([[-0.03, -0.03], [0.03, -0.03], [0.03, 0.03], [-0.03, 0.03]])
    starts, ends = np.array([[-0.05, 0.0], [0.0, -0.05]]), np.array([[0.0, 0.0], [0.0, 0.0]])
    assert steady(square, low) and not steady(square, TipModel(0.15))
    # steady: not checked, even with an estimate 1 cm from the leading edge (it cannot see that risk)
    assert safe_pushes(square, (0.02, 0.0), starts, ends, low).tolist() == [True, True]
    assert safe_pushes(square, (0.02, 0.0), starts, ends, TipModel(0.15)).tolist() == [False, False]
    tall = TipModel(0.10)
    plate = PLATE * [1, 3]                                       # 3 cm thick: along it is safe
    along = (np.array([[-0.08, 0.0]]), np.array([[-0.02, 0.0]]))
    across = (np.array([[0.0, -0.05]]), np.array([[0.0, 0.0]]))
    assert safe_pushes(plate, (0.0, 0.0), *along, tall).tolist() == [True]
    assert safe_pushes(plate, (0.0, 0.0), *across, tall).tolist() == [False]
    assert safe_pushes(PLATE, (0.0, 0.0), *along, tall).tolist() == [False]   # 1 cm: 20 deg off meets the side


def test_a_pcom_radius_asks_the_lever_of_every_centre_of_mass_near_the_estimate():
    """An upright block 3 cm thick, 9 cm tall (tall.yaml's): pushed along its length it is safe
    with the centre of mass on its midline, not with one 3 mm from a long side, which a disc of
    1 cm about the midline holds; the disc's points stay inside the footprint."""
    block = np.array([[-0.04, -0.015], [0.04, -0.015], [0.04, 0.015], [-0.04, 0.015]])
    along = (np.array([[-0.07, 0.0]]), np.array([[-0.02, 0.0]]))
    assert safe_pushes(block, (0.0, 0.0), *along, TipModel(0.09)).tolist() == [True]
    assert safe_pushes(block, (0.0, -0.012), *along, TipModel(0.09)).tolist() == [False]
    assert safe_pushes(block, (0.0, 0.0), *along, TipModel(0.09, pcom_radius=0.01)).tolist() == [False]
    disc = pcom_disc(block, (0.0, 0.0), 0.02)
    assert np.abs(disc[:, 1]).max() < 0.015 and np.linalg.norm(disc, axis=1).max() == pytest.approx(0.02)
    assert len(pcom_disc(block, (0.0, 0.0), 0.0)) == 0


def test_pushes_across_a_plate_on_edge_are_unsafe_and_along_it_safe():
    model = TipModel(0.10, 0.5, 0.005, spread_deg=0.0)
    starts = np.array([[0.0, -0.03], [-0.08, 0.0], [0.08, 0.0], [0.03, 0.03]])
    ends = np.array([[0.0, 0.02], [-0.02, 0.0], [0.02, 0.0], [0.03, -0.02]])
    assert safe_pushes(PLATE, (0.0, 0.0), starts, ends, model).tolist() == [False, True, True, False]
    # a centre of mass 3 cm toward +x: pushing toward +x leaves a 2 cm lever, too short
    assert safe_pushes(PLATE, (0.03, 0.0), starts, ends, model).tolist() == [False, False, True, False]


def test_unknown_height_or_a_steady_object_keeps_every_push_and_a_wrong_com_falls_back():
    starts, ends = np.array([[0.0, -0.03]]), np.array([[0.0, 0.02]])
    assert safe_pushes(PLATE, (0.0, 0.0), starts, ends, TipModel(0.0)).tolist() == [True]
    flat = TipModel(0.004, 0.5, 0.0)                # the 5 mm lever across suffices: steady
    assert steady(PLATE, flat) and safe_pushes(PLATE, (0.0, 0.3), starts, ends, flat).tolist() == [True]
    low = TipModel(0.004, 0.5, 0.003, 0.0)          # needs 5.5 mm: only pushes along the plate are safe
    along = (np.array([[-0.08, 0.0]]), np.array([[-0.02, 0.0]]))
    assert not steady(PLATE, low) and safe_pushes(PLATE, (0.0, 0.0), starts, ends, low).tolist() == [False]
    assert safe_pushes(PLATE, (0.0, 0.0), *along, low).tolist() == [True]
    assert safe_pushes(PLATE, (0.0, 0.3), *along, low).tolist() == [False]                 # outside the hull
    assert safe_pushes(PLATE, (0.0, 0.3), *along, low, fallback=(0.0, 0.0)).tolist() == [True]


def test_height_problem():
    assert height_problem(0.12) == ''
    assert height_problem(0.0) == ''
    assert 'not in' in height_problem(float('nan'))
    assert 'not in' in height_problem(-0.01)
    assert 'not a number' in height_problem('tall')


def test_the_spread_also_checks_directions_turned_from_the_push():
    along = (np.array([[-0.08, 0.0]]), np.array([[-0.02, 0.0]]))
    # along the plate, a force turned 25 deg meets the long side 5 mm / sin 25 deg = 1.2 cm away
    assert safe_pushes(PLATE, (0.0, 0.0), *along, TipModel(0.10, 0.5, 0.005, 25.0)).tolist() == [False]
    assert safe_pushes(PLATE, (0.0, 0.0), *along, TipModel(0.02, 0.5, 0.0, 25.0)).tolist() == [True]


def test_footprint_views_undo_the_parallax_of_a_tall_prism():
    camera, plane, h = np.array([0.0, 0.0, 1.5]), 0.02, 0.10
    bottom = PLATE + [0.2, 0.0]
    seen_bottom = bottom * (1.5 - plane) / 1.5               # rays met with z = plane
    seen_top = bottom * (1.5 - plane) / (1.5 - h)
    silhouette = np.vstack([seen_bottom, seen_top])
    views, com = footprint_views(silhouette, np.mean(silhouette, 0), h, camera, plane)
    # the first view holds the true bottom, the second the top face moved onto it
    assert views[0][:4] == pytest.approx(bottom)
    assert views[1][4:] == pytest.approx(bottom)
    lever = np.min([levers(v, (0.2, 0.0), np.array([[1.0, 0.0]])) for v in views], axis=0)
    assert lever == pytest.approx([0.05], abs=1e-6)          # the silhouette alone says more
    assert levers(silhouette, (0.2, 0.0), np.array([[1.0, 0.0]]))[0] > 0.055
    assert com[0] == pytest.approx(0.2, abs=0.01)


# ---- the planner ---------------------------------------------------------------------------------
class ConstantFde(torch.nn.Module):
    def forward(self, feats):
        return torch.zeros(len(feats), 3)


def _planner_on(shape, height):
    camera = top_camera()
    cfg = PlannerConfig(candidates=40, candidate_source='uniform', stage2_search='lookahead',
                        lookahead_depth=1, lookahead_branch=4, object_height=height)
    planner = TwoStagePlanner(None, ConstantFde(), camera, cfg)
    mask = polygon_mask(camera, shape)
    state = mask_state(mask, camera)
    planner.start(Goal(state.vcom[0] + 0.1, state.vcom[1], 0.5), mask, state)
    return planner, mask, state


def test_the_planner_ends_the_episode_where_no_push_is_safe():
    planner, mask, state = _planner_on(PLATE * [1, 1.5], 0.10)
    d = planner.decide(mask, state, state.vcom)
    assert d.done and d.outcome == OUTCOME_FAILED and d.cause == CAUSE_NO_CANDIDATE
    assert 'no push is safe from tipping' in d.reason and planner.total_steps == 0
    for height in (0.0, 0.03):                       # unknown, or low enough: it pushes
        planner, mask, state = _planner_on(PLATE * [1, 1.5] if height == 0 else PLATE * [1, 6], height)
        d = planner.decide(mask, state, state.vcom)
        assert not d.done and d.start is not None, height
