"""Shapes, losses and streaming behaviour of FDE, PPE, CAP and the mask encoder (no data files)."""
import math

import numpy as np
import pytest
import torch

from push_planner.models.cap import CAP, uniform_nll
from push_planner.models.encoder import MaskAutoencoder, MaskEncoder, tile_masks
from push_planner.models.fde import FDE, delta_errors
from push_planner.models.ppe import (PPE, PpeTracker, sequence_weights, spread_nll, step_features,
                                     weighted_mse)

torch.set_num_threads(1)


def _masks(b, t=None, seed=0):
    rng = np.random.default_rng(seed)
    shape = (b, 64, 64) if t is None else (b, t, 64, 64)
    return torch.as_tensor(rng.random(shape) < 0.3)


def test_fde_maps_features_to_deltas_in_physical_units():
    torch.manual_seed(0)
    model = FDE()
    feats = np.random.default_rng(0).normal(size=(100, 11)).astype(np.float32)
    deltas = np.random.default_rng(1).normal([0.01, -0.02, 0.1], [0.005, 0.01, 0.2], (100, 3))
    model.set_normalisation(feats, deltas)
    assert model(torch.as_tensor(feats[:7])).shape == (7, 3)
    with torch.no_grad():
        model.net[-1].weight.zero_()
        model.net[-1].bias.zero_()
    out = model(torch.as_tensor(feats[:4]))
    np.testing.assert_allclose(out.detach().numpy(), np.tile(deltas.mean(0), (4, 1)), atol=1e-6)
    assert torch.isfinite(model.loss(torch.as_tensor(feats), torch.as_tensor(deltas).float()))


def _turned(feats: np.ndarray, angle: float) -> np.ndarray:
    """The features of the same push and object turned by `angle` about the table's origin."""
    c, s = math.cos(angle), math.sin(angle)
    r = np.array([[c, -s], [s, c]], np.float32)
    out = feats.copy()
    for a in (0, 2, 4, 6, 8):          # end, contact and PCOM relative to the VCOM, normal, VCOM
        out[:, a:a + 2] = feats[:, a:a + 2] @ r.T
    return out


@pytest.mark.parametrize('frame, turns_with_the_push', [('push', True), ('table', False)])
def test_only_the_push_frame_fde_turns_its_prediction_with_the_push(frame, turns_with_the_push):
    torch.manual_seed(0)
    model = FDE(frame=frame)
    feats = np.random.default_rng(0).normal(0.0, 0.03, size=(50, 11)).astype(np.float32)
    feats[:, 10] = 0.006
    model.set_normalisation(feats, np.random.default_rng(1).normal(0.0, 0.02, (50, 3)))
    with torch.no_grad():
        before = model(torch.as_tensor(feats)).numpy()
        after = model(torch.as_tensor(_turned(feats, 1.1))).numpy()
    c, s = math.cos(1.1), math.sin(1.1)
    expected = np.column_stack([before[:, :2] @ np.array([[c, -s], [s, c]]).T, before[:, 2]])
    assert np.allclose(after, expected, atol=1e-5) == turns_with_the_push


def test_an_fde_with_shape_inputs_reads_them_and_still_turns_with_the_push():
    torch.manual_seed(0)
    model = FDE(frame='push', shape_samples=4)
    rng = np.random.default_rng(0)
    feats = np.concatenate([rng.normal(0.0, 0.03, (50, 11)), rng.uniform(0.02, 0.06, (50, 4))], 1).astype(np.float32)
    feats[:, 10] = 0.006
    model.set_normalisation(feats, rng.normal(0.0, 0.02, (50, 3)))
    assert model.in_mean.shape == (13,)
    turned = feats.copy()
    turned[:, :11] = _turned(feats[:, :11], 1.1)     # the shape samples are already push-relative
    with torch.no_grad():
        before, after = model(torch.as_tensor(feats)).numpy(), model(torch.as_tensor(turned)).numpy()
        other = feats.copy()
        other[:, 11:] += 0.01
        assert not np.allclose(model(torch.as_tensor(other)).numpy(), before, atol=1e-4)
    c, s = math.cos(1.1), math.sin(1.1)
    np.testing.assert_allclose(after[:, :2], before[:, :2] @ np.array([[c, -s], [s, c]]).T, atol=1e-5)
    np.testing.assert_allclose(after[:, 2], before[:, 2], atol=1e-5)
    with pytest.raises(ValueError, match='shape_samples'):
        FDE(shape_samples=-1)


def test_the_push_frame_fde_predicts_the_mean_change_of_its_frame_turned_back():
    model = FDE(frame='push')
    feats = np.zeros((2, 11), np.float32)
    feats[:, 0:2] = [[0.03, 0.0], [0.0, 0.03]]       # the ends: pushes along +x and along +y
    feats[:, 10] = 0.006
    model.set_normalisation(feats[:1].repeat(4, 0), np.array([[0.02, 0.005, 0.1]] * 4))
    with torch.no_grad():
        model.net[-1].weight.zero_()
        model.net[-1].bias.zero_()
        out = model(torch.as_tensor(feats)).numpy()
    np.testing.assert_allclose(out, [[0.02, 0.005, 0.1], [-0.005, 0.02, 0.1]], atol=1e-6)
    torch.manual_seed(0)
    model.net[-1].reset_parameters()             # the `mean` baseline does not use the network
    with torch.no_grad():
        mean = model.mean_prediction(torch.as_tensor(feats)).numpy()
    np.testing.assert_allclose(mean, [[0.02, 0.005, 0.1], [-0.005, 0.02, 0.1]], atol=1e-6)
    with pytest.raises(ValueError, match='frame must be one of'):
        FDE(frame='object')


def test_delta_errors_units():
    errs = delta_errors(np.array([[0.002, -0.001, math.radians(3)]]), np.zeros((1, 3)))
    assert errs['mae_dx_mm'] == pytest.approx(2.0)
    assert errs['rmse_dy_mm'] == pytest.approx(1.0)
    assert errs['mae_dyaw_deg'] == pytest.approx(3.0)


def test_ppe_eq4_weights_match_hand_computation():
    lengths = torch.tensor([3, 1, 8])
    mask = torch.arange(8)[None] < lengths[:, None]
    w = sequence_weights(mask)
    expected = torch.zeros(3, 8)
    expected[0, :3] = torch.tensor([1, 2, 3]) / 6 / 3
    expected[1, 0] = 1.0
    expected[2] = torch.arange(1, 9) / 36 / 8
    torch.testing.assert_close(w, expected)
    torch.testing.assert_close((w * lengths[:, None]).sum(1), torch.ones(3))  # alphas sum to 1


def test_ppe_loss_ignores_padding_and_equals_eq4():
    mask = torch.arange(8)[None] < torch.tensor([[2], [4]])
    pred, target = torch.zeros(2, 8, 2), torch.zeros(2, 8, 2)
    pred[0, 0], pred[0, 1] = torch.tensor([1.0, 0.0]), torch.tensor([0.0, 2.0])
    pred[1, 3] = torch.tensor([3.0, 0.0])
    loss = weighted_mse(pred, target, mask)
    seq0 = (1 / 3 * 1 + 2 / 3 * 4) / 2
    seq1 = (4 / 10 * 9) / 4
    assert float(loss) == pytest.approx((seq0 + seq1) / 2)
    pred[:, 5:] = 1e3  # padding
    assert float(weighted_mse(pred, target, mask)) == pytest.approx((seq0 + seq1) / 2)


def test_ppe_shapes_and_tracker_matches_batch_forward():
    torch.manual_seed(0)
    model = PPE().eval()
    rng = np.random.default_rng(0)
    crop, crop_next = _masks(1, 5, 1), _masks(1, 5, 2)
    action, vcom = rng.normal(0, 0.05, (5, 4)), rng.normal(0, 0.05, (5, 2))
    vcom_next, contact, normal = vcom + 0.01, vcom + 0.03, np.tile([0.0, 1.0], (5, 1))
    feats = torch.as_tensor(step_features(action, vcom, vcom_next, contact, normal))[None]
    out, (h, c) = model(crop, crop_next, feats)
    assert out.shape == (1, 5, 2) and h.shape == (2, 1, 64)
    tracker = PpeTracker(model)
    np.testing.assert_allclose(tracker.estimate(vcom[0]), vcom[0])
    for t in range(5):
        pcom = tracker.update(crop[0, t].numpy(), crop_next[0, t].numpy(), action[t], vcom[t],
                              vcom_next[t], contact[t], normal[t])
        np.testing.assert_allclose(pcom, vcom_next[t] + out[0, t].detach().numpy() / 100,
                                   atol=1e-6)
    assert tracker.steps == 5
    tracker.reset()
    np.testing.assert_allclose(tracker.estimate(vcom[3]), vcom[3])


def test_spread_nll_is_least_at_the_errors_own_sigma():
    rng = np.random.default_rng(0)
    err2 = torch.as_tensor((rng.normal(0, 0.7, (20000, 2)) ** 2).sum(1))
    grid = torch.linspace(-1.5, 0.5, 201)
    nll = torch.stack([spread_nll(g.expand_as(err2), err2) for g in grid])
    assert float(torch.exp(grid[int(torch.argmin(nll))])) == pytest.approx(0.7, rel=0.03)


def test_tracker_spread_is_the_prior_then_the_heads():
    torch.manual_seed(0)
    model = PPE().eval()
    model.spread_prior.fill_(1.3)
    rng = np.random.default_rng(1)
    crop, crop_next = _masks(1, 3, 1), _masks(1, 3, 2)
    action, vcom = rng.normal(0, 0.05, (3, 4)), rng.normal(0, 0.05, (3, 2))
    vcom_next, contact, normal = vcom + 0.01, vcom + 0.03, np.tile([0.0, 1.0], (3, 1))
    feats = torch.as_tensor(step_features(action, vcom, vcom_next, contact, normal))[None]
    with torch.no_grad():
        sigma = torch.exp(model.log_spread(model.encode(crop, crop_next, feats)[0]))[0].numpy() / 100
    tracker = PpeTracker(model)
    assert tracker.std == pytest.approx(0.013)
    for t in range(3):
        tracker.update(crop[0, t].numpy(), crop_next[0, t].numpy(), action[t], vcom[t], vcom_next[t],
                       contact[t], normal[t])
        assert tracker.std == pytest.approx(float(sigma[t]), rel=1e-5) and tracker.std > 0
    tracker.reset()
    assert tracker.std == pytest.approx(0.013)


def test_step_features_are_relative_to_vcom_in_cm():
    f = step_features([0.11, 0.2, 0.13, 0.2], [0.1, 0.2], [0.105, 0.2], [0.12, 0.2], [-1.0, 0.0])
    np.testing.assert_allclose(f, [1, 0, 3, 0, 0.5, 0, 2, 0, -1, 0], atol=1e-5)


def test_encoder_size_and_autoencoder_shapes():
    enc = MaskEncoder()
    n_params = sum(p.numel() for p in enc.parameters())
    assert 100_000 <= n_params <= 300_000
    masks = _masks(4)
    assert enc(tile_masks(masks)).shape == (4, 128)
    ae = MaskAutoencoder()
    assert ae(masks).shape == (4, 64, 64)
    assert ae.loss(masks).item() > 0


def test_cap_mixture_nll_matches_torch_distributions():
    torch.manual_seed(0)
    cap = CAP().eval()
    crop, goal, pcom = _masks(3, seed=1), _masks(3, seed=2), torch.randn(3, 2) * 0.01
    mix = cap(crop, goal, pcom)
    torch.testing.assert_close(mix.weights.sum(-1), torch.ones(3))
    action = torch.randn(3, 4) * 0.05
    ref = torch.distributions.MixtureSameFamily(
        torch.distributions.Categorical(logits=mix.log_pi),
        torch.distributions.Independent(torch.distributions.Normal(mix.mu, mix.sigma), 1))
    nll = CAP.nll(mix, action)
    assert torch.isfinite(nll).all()
    torch.testing.assert_close(nll, -ref.log_prob(action * 100), rtol=1e-4, atol=1e-4)


def test_cap_encoder_is_frozen_and_samples_follow_the_mixture():
    torch.manual_seed(0)
    cap = CAP()
    cap.train()
    assert not cap.encoder.training
    assert not any(p.requires_grad for p in cap.encoder.parameters())
    with torch.no_grad():  # one component at mu = (1, 2, 3, 4) cm, sigma = 1 cm
        last = cap.head[-1]
        last.weight.zero_()
        last.bias.zero_()
        last.bias[0] = 20.0
        last.bias[5:9] = torch.tensor([1.0, 2.0, 3.0, 4.0])
    samples = cap.sample(_masks(1)[0].numpy(), _masks(1, seed=3)[0].numpy(), [0.0, 0.01], 4000,
                         torch.Generator().manual_seed(0))
    assert samples.shape == (4000, 4)
    np.testing.assert_allclose(samples.mean(0), [0.01, 0.02, 0.03, 0.04], atol=1e-3)
    np.testing.assert_allclose(samples.std(0), 0.01, rtol=0.1)


def test_uniform_nll_is_log_box_volume_in_cm():
    lo, hi = np.full(4, -0.1), np.full(4, 0.1)
    assert uniform_nll(np.zeros((5, 4)), lo, hi) == pytest.approx(4 * math.log(20.0))
    assert uniform_nll(np.full((1, 4), 0.2), lo, hi) == math.inf


def _encoder_with_statistics(seed):
    """A MaskEncoder whose BatchNorms carry non-trivial eval statistics and affine weights."""
    torch.manual_seed(seed)
    enc = MaskEncoder().eval()
    with torch.no_grad():
        for bn in (m for m in enc.modules() if isinstance(m, torch.nn.BatchNorm2d)):
            bn.running_mean.uniform_(-0.5, 0.5)
            bn.running_var.uniform_(0.2, 3.0)
            bn.weight.uniform_(0.5, 1.5)
            bn.bias.uniform_(-0.3, 0.3)
    return enc


def test_frozen_encoder_pass_is_the_eval_forward_and_follows_new_weights():
    enc = _encoder_with_statistics(0)
    masks = _masks(6, seed=4)
    with torch.no_grad():
        ref = enc(tile_masks(masks))
    assert ref.abs().max() > 0.1
    torch.testing.assert_close(enc.frozen(masks), ref, rtol=0, atol=1e-5)
    enc.load_state_dict(_encoder_with_statistics(1).state_dict())   # the folded weights follow
    with torch.no_grad():
        ref_new = enc(tile_masks(masks))
    assert (ref_new - ref).abs().max() > 0.1
    torch.testing.assert_close(enc.frozen(masks), ref_new, rtol=0, atol=1e-5)


def test_cap_samples_through_the_frozen_pass_as_through_encode():
    cap = CAP().eval()
    cap.encoder.load_state_dict(_encoder_with_statistics(2).state_dict())
    crop, goal = _masks(1, seed=6)[0].numpy(), _masks(1, seed=7)[0].numpy()
    fast = cap.sample(crop, goal, [0.005, 0.0], 200, torch.Generator().manual_seed(3))
    feats = cap.encode(torch.as_tensor(np.stack([crop, goal])))
    ref = cap.sample_from_features(feats[:1], feats[1:], torch.tensor([[0.005, 0.0]]), 200,
                                   torch.Generator().manual_seed(3))
    np.testing.assert_allclose(fast, ref, rtol=0, atol=1e-6)
