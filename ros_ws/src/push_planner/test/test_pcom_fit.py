"""The PCOM fit: the posterior over PCOMs inside the object that explain the episode's pushes."""
import math

import numpy as np
import pytest
import torch

from push_perception.geometry import first_contacts, inside_polygon, mask_state
from push_planner.planning.goal import Goal
from push_planner.planning.pcom_fit import FitConfig, PcomFit
from push_planner.planning.presets import preset_config
from push_planner.planning.two_stage import TwoStagePlanner

from synthetic_masks import place, polygon_mask, top_camera  # noqa: E402

L_SHAPE = np.array([[0.0, 0.0], [0.08, 0.0], [0.08, 0.03], [0.03, 0.03], [0.03, 0.07], [0.0, 0.07]])
SQUARE = np.array([[-0.04, -0.04], [0.04, -0.04], [0.04, 0.04], [-0.04, 0.04]])


class LeverFde(torch.nn.Module):
    """A fake FDE: 1 cm along the push, turned by 10 rad per metre of the push line's lever arm
    about the PCOM (features: end - vcom, contact - vcom, normal, vcom, pcom - vcom, area)."""

    def forward(self, feats):
        u = feats[:, 0:2] - feats[:, 2:4]
        u = u / u.norm(dim=1, keepdim=True)
        arm = feats[:, 2:4] - feats[:, 8:10]
        turn = 10.0 * (arm[:, 0] * u[:, 1] - arm[:, 1] * u[:, 0])
        return torch.cat([0.01 * u, turn[:, None]], 1)


def _rot(v, yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def test_inside_polygon_follows_a_concave_polygon():
    points = np.array([[0.01, 0.01], [0.06, 0.01], [0.06, 0.05], [0.01, 0.06], [-0.01, 0.01], [0.09, 0.02]])
    np.testing.assert_array_equal(inside_polygon(points, L_SHAPE), [True, True, False, True, False, False])


def test_the_grid_fills_the_contour_only():
    fit = PcomFit(LeverFde(), L_SHAPE + (0.1, -0.05), np.array([0.1, -0.05]))
    assert len(fit.grid) > 100 and np.all(inside_polygon(fit.grid, L_SHAPE))


def test_no_push_gives_the_prior():
    fit = PcomFit(LeverFde(), SQUARE, np.zeros(2))
    estimate, std = fit.estimate([0.01, 0.0], np.zeros(2), 0.0)
    assert np.array_equal(estimate, [0.01, 0.0]) and math.isnan(std)


def test_pushes_pull_the_estimate_to_the_true_pcom_as_the_object_moves_and_turns():
    """The object moves and turns between pushes; the fit follows it in the object's frame."""
    model, truth = LeverFde(), np.array([0.02, -0.015])        # object frame, from the VCOM
    fit = PcomFit(model, SQUARE, np.zeros(2), FitConfig(prior_scale=0.05))
    rng = np.random.default_rng(0)
    vcom, yaw, stds, errors = np.zeros(2), 0.0, [], []
    for k in range(8):
        theta = rng.uniform(-math.pi, math.pi)
        u = np.array([math.cos(theta), math.sin(theta)])
        contact = vcom + _rot(rng.uniform(-0.03, 0.03, 2), yaw)
        end = contact + 0.025 * u
        pcom = vcom + _rot(truth, yaw)
        feats = np.concatenate([end - vcom, contact - vcom, -u, vcom, pcom - vcom, [0.0064]])
        observed = model(torch.tensor(feats[None], dtype=torch.float32))[0].double().numpy()
        fit.add(end, contact, -u, vcom, yaw, 0.0064, observed)
        vcom, yaw = vcom + observed[:2], yaw + observed[2]
        estimate, std = fit.estimate(vcom, vcom, yaw)            # the prior: the VCOM
        errors.append(np.linalg.norm(estimate - (vcom + _rot(truth, yaw))))
        stds.append(std)
    assert errors[-1] < 0.1 * np.linalg.norm(truth) and stds[-1] < 0.5 * stds[0]   # from 25 mm off
    assert len(fit) == 8


def test_the_reported_spread_is_the_posterior_spread_times_the_scale():
    """spread_scale widens what is reported, not what is estimated."""
    model, out = LeverFde(), {}
    for scale in (1.0, 2.0):
        fit = PcomFit(model, SQUARE, np.zeros(2), FitConfig(prior_scale=0.01, spread_scale=scale))
        contact, end = np.array([-0.04, 0.01]), np.array([-0.015, 0.01])
        feats = np.concatenate([end, contact, [-1.0, 0.0], [0.0, 0.0], [0.01, 0.005], [0.0064]])
        observed = model(torch.tensor(feats[None], dtype=torch.float32))[0].double().numpy()
        fit.add(end, contact, [-1.0, 0.0], np.zeros(2), 0.0, 0.0064, observed)
        out[scale] = fit.estimate([0.0, 0.0], np.zeros(2), 0.0)
    np.testing.assert_array_equal(out[1.0][0], out[2.0][0])
    assert out[1.0][1] > 0 and out[2.0][1] == pytest.approx(2 * out[1.0][1])
    assert FitConfig().spread_scale == 2.0                  # the calibration of bench_pcom_fit


def test_the_prior_holds_where_the_pushes_say_nothing():
    """Pushes through the VCOM along x tell nothing about the PCOM's x: there the prior stays."""
    model = LeverFde()
    fit = PcomFit(model, SQUARE, np.zeros(2), FitConfig(prior_scale=0.01))
    for _ in range(5):
        contact, end = np.array([-0.04, 0.0]), np.array([-0.015, 0.0])
        feats = np.concatenate([end, contact, [-1.0, 0.0], [0.0, 0.0], [0.01, 0.0], [0.0064]])
        observed = model(torch.tensor(feats[None], dtype=torch.float32))[0].double().numpy()
        fit.add(end, contact, [-1.0, 0.0], np.zeros(2), 0.0, 0.0064, observed)
    estimate, _ = fit.estimate([0.01, 0.0], np.zeros(2), 0.0)
    assert estimate[0] == pytest.approx(0.01, abs=0.002) and abs(estimate[1]) < 0.002


def test_the_full_planner_plans_with_the_fitted_pcom():
    """In a world that moves as the fake FDE says, with the PCOM 2 cm off the VCOM, the planner
    given the VCOM as its PCOM plans with an estimate that approaches the true PCOM push by push."""
    camera, model = top_camera(), LeverFde()
    pose, truth = np.array([0.0, 0.0, 0.0]), np.array([0.0, 0.02])     # object frame, from the VCOM
    planner = TwoStagePlanner(None, model, camera, preset_config('full', push_memory=False))
    mask = polygon_mask(camera, place(SQUARE, *pose))
    state = mask_state(mask, camera)
    planner.start(Goal(0.2, 0.0, 0.0), mask, state)
    errors = []
    for _ in range(4):
        d = planner.decide(mask, state, state.vcom)
        assert not d.done, d.reason
        pcom = state.vcom + _rot(truth, pose[2])
        errors.append(np.linalg.norm(d.pcom - pcom))
        assert math.isnan(d.pcom_std) == (len(errors) == 1)       # a spread once a push is in
        c = first_contacts(state.contour, state.normals, d.start[None], d.end[None])
        feats = np.concatenate([d.end - state.vcom, c.point[0] - state.vcom, c.normal[0], state.vcom,
                                pcom - state.vcom, [state.area]])
        change = model(torch.tensor(feats[None], dtype=torch.float32))[0].double().numpy()
        centre = state.vcom + change[:2]
        pose = np.array([*(centre - _rot(state.vcom - pose[:2], change[2])), pose[2] + change[2]])
        mask = polygon_mask(camera, place(SQUARE, *pose))
        state = mask_state(mask, camera)
    assert errors[0] == pytest.approx(0.02, abs=1e-3)          # the first decision: the VCOM given
    assert errors[-1] < 0.5 * errors[0]
