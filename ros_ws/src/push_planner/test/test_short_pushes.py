"""Short stage-2 pushes (planning/short_pushes.py): their geometry, their predicted change, their use,
and the weight of what they show in the push memory and the PCOM fit."""
import dataclasses
import math

import numpy as np
import pytest
import torch

from push_perception.geometry import PUSH_FORWARD, first_contacts, mask_state
from push_planner.planning.goal import Goal
from push_planner.planning.pcom_fit import FitConfig, PcomFit
from push_planner.planning.presets import preset_config
from push_planner.planning.push_memory import MemoryConfig, PushMemory
from push_planner.planning.short_pushes import FULL, full_length, scaled, shortened, travel_share
from push_planner.planning.tolerances import with_tolerances
from push_planner.planning.two_stage import STAGE_ORIENT, TwoStagePlanner

from synthetic_masks import place, polygon_mask, top_camera  # noqa: E402

torch.set_num_threads(1)
SQUARE = np.array([[-0.03, -0.03], [0.03, -0.03], [0.03, 0.03], [-0.03, 0.03]])
NORMALS = np.array([[0.0, -1.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]])


def full_pushes():
    """Two full-length pushes on SQUARE: from the left at y = 1 cm and from below at a slant."""
    starts = np.array([[-0.06, 0.01], [0.0, -0.06]])
    d = np.array([[1.0, 0.0], [0.6, 0.8]])
    c = first_contacts(SQUARE, NORMALS, starts, starts + 0.2 * d)
    ends = starts + (c.travel + PUSH_FORWARD)[:, None] * d
    return starts, ends, c.point, c.normal


def test_shortened_pushes_stop_at_half_and_a_quarter_of_the_travel():
    roots = shortened(full_pushes(), 2, PUSH_FORWARD)
    assert all(len(a) == 6 for a in roots)
    share = travel_share(SQUARE, NORMALS, roots[0], roots[1], PUSH_FORWARD)
    assert share == pytest.approx([1, 1, 0.5, 0.5, 0.25, 0.25], abs=1e-9)
    assert np.array_equal(roots[0][:2], roots[0][4:]) and np.array_equal(roots[2][:2], roots[2][2:4])
    back = full_length(roots[0], roots[1], share, PUSH_FORWARD)
    assert back == pytest.approx(np.tile(full_pushes()[1], (3, 1)), abs=1e-12)


def test_a_push_that_stops_before_the_object_has_no_share():
    starts = np.array([[-0.06, 0.0]])
    assert travel_share(SQUARE, NORMALS, starts, starts + [[0.02, 0.0]], PUSH_FORWARD)[0] == 0.0


def test_changes_scale_with_the_share_and_full_pushes_stay_bit_identical():
    changes = np.array([[0.01, 0.002, 0.1], [0.02, 0.0, -0.2]])
    out = scaled(changes, np.array([1.0, 0.25]))
    assert out[0].tolist() == changes[0].tolist()
    assert out[1] == pytest.approx([0.005, 0.0, -0.05])
    assert scaled(changes, np.array([FULL, FULL])).tolist() == changes.tolist()


class SlideAndTurnFde(torch.nn.Module):
    """A fake FDE: a full push moves the object 1 cm along itself and turns it by 10 rad per metre
    that its contact lies beside the VCOM (cross product of the direction and the contact)."""

    def forward(self, feats):
        d = feats[:, 0:2] - feats[:, 2:4]
        d = d / d.norm(dim=1, keepdim=True).clamp_min(1e-9)
        c = feats[:, 2:4]
        return torch.cat([d * 0.01, (10.0 * (d[:, 0] * c[:, 1] - d[:, 1] * c[:, 0]))[:, None]], 1)


def stage2_push(short_pushes: int):
    """(decision, share of its travel, the planner) of the full planner at 1 cm / 3 deg, uniform
    candidates, on a square 2 mm from its goal and about 4 deg off it (as its yaw tracker sees it)."""
    camera = top_camera()
    config = dataclasses.replace(with_tolerances(preset_config('full', candidate_source='uniform', push_memory=False,
                                                               pcom_fit=False), 0.01, 3.0),
                                 stage2_short_pushes=short_pushes)
    planner = TwoStagePlanner(None, SlideAndTurnFde(), camera, config)
    mask = polygon_mask(camera, place(SQUARE, 0.0, 0.0, 0.0))
    state = mask_state(mask, camera)
    planner.start(Goal(state.vcom[0] + 0.002, state.vcom[1], math.radians(4.0)), mask, state)
    d = planner.decide(mask, state, state.vcom)
    assert d.stage == STAGE_ORIENT, d.reason
    share = travel_share(state.contour, state.normals, d.start[None], d.end[None], config.push_forward)[0]
    return d, share, planner


def test_near_a_tight_goal_the_look_ahead_takes_a_short_push_that_reaches_it():
    """A full push moves the square 1 cm, out of the 5 mm target region; a quarter push moves it
    2.5 mm with a quarter of the turn, and the planner takes one predicted to end within the target."""
    d, share, planner = stage2_push(2)
    assert share == pytest.approx(0.25, abs=1e-6) or share == pytest.approx(0.5, abs=1e-6)
    assert 'look-ahead' in d.reason and '1.0 pushes to go' in d.reason
    assert math.hypot(*d.predicted[:2]) == pytest.approx(0.01 * share, rel=1e-5)
    assert abs(math.degrees(d.predicted[2] - d.dyaw)) < 1.5                  # the target: 1.5 deg
    full, _, _ = stage2_push(0)
    assert travel_share(planner._state.contour, planner._state.normals, full.start[None], full.end[None],
                        PUSH_FORWARD)[0] == pytest.approx(1.0)


def test_a_tight_region_turns_short_pushes_on_and_the_paper_region_not():
    assert with_tolerances(preset_config('full'), 0.01, 3.0).stage2_short_pushes == 2
    assert with_tolerances(preset_config('full'), 0.05, 10.0).stage2_short_pushes == 0
    with pytest.raises(ValueError, match='stage2_short_pushes'):
        preset_config('full', stage2_short_pushes=-1)


def test_a_short_push_weighs_less_in_the_push_memory():
    """One stored residual at the same push: weight w against the prior 0.5 moves the prediction
    w / (0.5 + w) of the way (1/16 for a quarter push's s^2)."""
    predicted, observed = np.array([0.01, 0.0, 0.2]), np.array([0.015, 0.002, -0.1])
    for weight in (1.0, 1 / 16):
        memory = PushMemory(MemoryConfig(prior=0.5))
        memory.add([0.0, -0.03], [0.0, 1.0], [0.0, 0.0], 0.0, predicted, observed, weight)
        out = memory.correct(predicted[None], [[0.0, -0.03]], [[0.0, 1.0]], [0.0, 0.0], 0.0)[0]
        assert out == pytest.approx(predicted + (observed - predicted) * weight / (0.5 + weight))


class LeverFde(torch.nn.Module):
    """A fake FDE: 1 cm along the push, turned by 10 rad per metre of the lever arm about the PCOM."""

    def forward(self, feats):
        u = feats[:, 0:2] - feats[:, 2:4]
        u = u / u.norm(dim=1, keepdim=True)
        arm = feats[:, 2:4] - feats[:, 8:10]
        return torch.cat([0.01 * u, 10.0 * (arm[:, 0] * u[:, 1] - arm[:, 1] * u[:, 0])[:, None]], 1)


def test_a_short_push_weighs_less_in_the_pcom_fit():
    """The same push and observation pull the posterior less, and leave it wider, at weight 1/16."""
    square = SQUARE * 4 / 3
    truth, model = np.array([0.02, -0.015]), LeverFde()
    u, contact = np.array([0.0, 1.0]), np.array([0.02, -0.04])
    end = contact + 0.025 * u
    feats = np.concatenate([end, contact, -u, [0.0, 0.0], truth, [0.0064]])
    observed = model(torch.tensor(feats[None], dtype=torch.float32))[0].double().numpy()
    results = []
    for weight in (1.0, 1 / 16):
        fit = PcomFit(model, square, np.zeros(2), FitConfig(prior_scale=0.05))
        fit.add(end, contact, -u, np.zeros(2), 0.0, 0.0064, observed, weight)
        results.append(fit.estimate(np.zeros(2), np.zeros(2), 0.0))
    (full, full_std), (short, short_std) = results
    assert short_std > full_std
    assert np.linalg.norm(short) < np.linalg.norm(full)          # nearer the prior, the VCOM
