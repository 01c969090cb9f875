"""Dataset loading, optimisation, training entry points and weights files on synthetic shards."""
import json

import numpy as np
import pytest
import torch

from push_planner.models.cap import CAP, dataset_targets, encode_steps, load_cap
from push_planner.training.dataset import PushDataset, split_by_sequence
from push_planner.models.encoder import MaskAutoencoder, load_encoder, tile_masks
from push_planner.models.fde import FDE, dataset_features, load_fde
from push_planner.models.ppe import PPE, dataset_batch, load_ppe, weighted_mse
from push_planner.training.synthetic_data import write_synthetic_dataset
from push_planner.training import (model_metrics, train_cap, train_encoder, train_fde, train_ppe,
                                   train_ppe_spread)
from push_planner.models.weights import WeightsError, load_model, save_model

torch.set_num_threads(1)


@pytest.fixture(scope='module')
def data_dir(tmp_path_factory):
    return write_synthetic_dataset(tmp_path_factory.mktemp('data'), 48, shard_size=20, seed=3)


@pytest.fixture(scope='module')
def ds(data_dir):
    return PushDataset.load(data_dir)


def test_dataset_loads_shards_in_schema(data_dir, ds):
    assert len(ds) == 48
    assert len(PushDataset.load(data_dir, max_sequences=25)) == 25  # stops inside shard 1
    with np.load(data_dir / 'shard_00001.npz') as shard:
        np.testing.assert_array_equal(ds.crops('crop', 20 + np.arange(3)), shard['crop'][:3])
    both = PushDataset.load(f'{data_dir},{data_dir}')              # folders one after the other
    assert len(both) == 96 and np.array_equal(both['delta'][48:], ds['delta'])
    with pytest.raises(FileNotFoundError, match='no shard'):
        PushDataset.load(f'{data_dir},{data_dir}/missing')
        np.testing.assert_array_equal(ds['delta'][20:40], shard['delta'])
    steps = ds.steps()
    assert len(steps) == ds.lengths.sum() and (steps[:, 1] < ds.lengths[steps[:, 0]]).all()
    assert ds.crops('crop_next', steps[:5, 0], steps[:5, 1]).shape == (5, 64, 64)
    sub = ds.subset(np.array([5, 2]))
    np.testing.assert_array_equal(sub.crops('crop', 1), ds.crops('crop', 2))


def test_split_by_sequence_is_disjoint_complete_and_seeded():
    train, val = split_by_sequence(50, 0.1, seed=4)
    assert len(val) == 5 and len(np.intersect1d(train, val)) == 0
    np.testing.assert_array_equal(np.union1d(train, val), np.arange(50))
    np.testing.assert_array_equal(split_by_sequence(50, 0.1, seed=4)[1], val)
    assert len(split_by_sequence(3, 0.1, seed=0)[1]) == 1


def _steps_reduce(loss_fn, params, lr, steps=30):
    opt = torch.optim.Adam(params, lr=lr)
    first = loss_fn().item()
    for _ in range(steps):
        loss = loss_fn()
        opt.zero_grad()
        loss.backward()
        opt.step()
    return first, loss_fn().item()


def test_optimisation_reduces_every_loss(ds):
    torch.manual_seed(0)
    steps = ds.steps()[:64]
    x = torch.as_tensor(dataset_features(ds, steps))
    y = torch.as_tensor(ds['delta'][steps[:, 0], steps[:, 1]])
    for frame in ('table', 'push'):
        fde = FDE(frame=frame)
        fde.set_normalisation(x.numpy(), y.numpy())
        first, last = _steps_reduce(lambda: fde.loss(x, y), fde.parameters(), 1e-3)
        assert last < 0.8 * first, frame

    ppe = PPE()
    crop, crop_next, feats, target, mask = dataset_batch(ds, np.arange(16))
    first, last = _steps_reduce(lambda: weighted_mse(ppe(crop, crop_next, feats)[0], target, mask),
                                ppe.parameters(), 1e-3)
    assert last < 0.8 * first

    cap = CAP()
    f_crop, f_next = encode_steps(cap.encode, ds, steps)
    pcom, action = (torch.as_tensor(a) for a in dataset_targets(ds, steps))
    first, last = _steps_reduce(lambda: CAP.nll(cap.mixture(f_crop, f_next, pcom), action).mean(),
                                cap.head.parameters(), 1e-3)
    assert last < first - 0.5

    ae = MaskAutoencoder()
    masks = torch.as_tensor(ds.crops('crop', steps[:32, 0], steps[:32, 1]))
    first, last = _steps_reduce(lambda: ae.loss(masks), ae.parameters(), 1e-3, steps=15)
    assert last < 0.7 * first


def test_a_push_frame_fde_trains_and_loads_as_one(data_dir, ds, tmp_path):
    train_fde.main(['--data-dir', str(data_dir), '--out-dir', str(tmp_path), '--epochs', '1',
                    '--batch-size', '16', '--frame', 'push'])
    assert json.loads((tmp_path / 'fde.json').read_text())['model_args'] == {'hidden': 64, 'frame': 'push', 'shape_samples': 0}
    fde = load_fde(tmp_path / 'fde.pt')
    assert fde.frame == 'push' and fde.in_mean.shape == (9,)
    steps = ds.steps()[:10]
    x = torch.as_tensor(dataset_features(ds, steps))
    assert torch.isfinite(fde(x)).all()


def test_a_shape_fde_trains_on_the_profiles_of_the_dataset_crops(data_dir, ds, tmp_path):
    from push_perception.shape_profile import crop_profiles, push_frame_samples
    train_fde.main(['--data-dir', str(data_dir), '--out-dir', str(tmp_path), '--epochs', '1',
                    '--batch-size', '16', '--frame', 'push', '--shape-samples', '6'])
    fde = load_fde(tmp_path / 'fde.pt')
    assert fde.shape_samples == 6 and fde.in_mean.shape == (9 + 6,)
    steps = ds.steps()[:10]
    x = dataset_features(ds, steps, 6, chunk=3)          # in chunks, as for the whole dataset
    profiles = crop_profiles(ds.crops('crop', steps[:, 0], steps[:, 1]))
    np.testing.assert_allclose(x[:, 11:], push_frame_samples(profiles, x[:, 0:2] - x[:, 2:4], 6))
    assert np.array_equal(x[:, :11], dataset_features(ds, steps))
    assert torch.isfinite(fde(torch.as_tensor(x))).all()


def _cfg(cls, data_dir, out_dir, **kw):
    return cls(data_dir=str(data_dir), out_dir=str(out_dir), epochs=2, batch_size=16, val_frac=0.2,
               **kw)


def test_training_entry_points_write_reloadable_weights(data_dir, ds, tmp_path):
    out = tmp_path / 'models'
    m = train_fde.train(_cfg(train_fde.FdeConfig, data_dir, out))
    assert m['n_val'] > 0 and np.isfinite(m['best_val_loss']) and 'mae_dx_mm' in m['val_errors']
    train_ppe.train(_cfg(train_ppe.PpeConfig, data_dir, out))
    batch = dataset_batch(ds, np.arange(4))
    before = load_ppe(out / 'ppe.pt')(*batch[:3])[0]
    state = torch.load(out / 'ppe.pt', weights_only=True)
    torch.save({k: v for k, v in state.items() if not k.startswith('spread')}, out / 'ppe.pt')
    with pytest.raises(WeightsError, match='missing spread'):     # weights without the spread head
        load_ppe(out / 'ppe.pt')
    torch.save(state, out / 'ppe.pt')
    spread = train_ppe_spread.train(train_ppe_spread.SpreadConfig(data_dir=str(data_dir), models_dir=str(out),
                                                                  epochs=30))
    ppe = load_ppe(out / 'ppe.pt')
    torch.testing.assert_close(ppe(*batch[:3])[0], before, rtol=0, atol=0)   # the estimate is kept
    assert spread['val_nll_curve'][spread['best_epoch'] - 1] == min(spread['val_nll_curve'])
    assert float(ppe.spread_prior) * 10 == pytest.approx(spread['spread_prior_mm'])
    info = json.loads((out / 'ppe.json').read_text())
    assert info['metrics']['spread']['val']['steps'] > 0 and 'best_val_loss' in info['metrics']
    assert info['config']['spread']['epochs'] == 30 and info['config']['epochs'] in (1, 2)
    train_encoder.main(['--data-dir', str(data_dir), '--out-dir', str(out), '--epochs', '1',
                        '--max-masks', '64'])
    m = train_cap.train(_cfg(train_cap.CapConfig, data_dir, out, encoder=str(out / 'encoder.pt')))
    assert np.isfinite(m['best_val_loss']) and np.isfinite(m['uniform_val_nll'])
    for name in ('fde', 'ppe', 'encoder', 'cap'):
        assert (out / f'{name}_curve.png').stat().st_size > 1000
        info = json.loads((out / f'{name}.json').read_text())
        assert info['config']['epochs'] in (1, 2) and 'best_val_loss' in info['metrics']
        expected = 'cuda' if torch.cuda.is_available() else 'cpu'        # --device auto
        assert info['config']['device'] == expected and 'device' in info['metrics']

    steps = ds.steps()[:10]
    x = torch.as_tensor(dataset_features(ds, steps))
    fde = load_fde(out / 'fde.pt')
    assert not torch.equal(fde.in_std, torch.ones(11))  # normalisation travelled with the weights
    torch.testing.assert_close(fde(x), load_fde(out / 'fde.pt')(x))
    torch.testing.assert_close(load_ppe(out / 'ppe.pt')(*batch[:3])[0],
                               load_ppe(out / 'ppe.pt')(*batch[:3])[0])
    masks = torch.as_tensor(ds.crops('crop', steps[:, 0], steps[:, 1]))
    cap = load_cap(out / 'cap.pt')
    encoder = load_encoder(out / 'encoder.pt')
    torch.testing.assert_close(cap.encode(masks), encoder(tile_masks(masks)))

    model_metrics.main(['--models-dir', str(out), '--heldout', str(data_dir), '--novel',
                        str(data_dir), '--samples', '20', '--max-cap-steps', '5'])
    metrics = json.loads((out / 'metrics.json').read_text())
    assert metrics['fde']['steps'] == ds.lengths.sum()
    assert metrics['fde']['rigid']['mae_dyaw_deg'] == pytest.approx(
        np.degrees(np.abs(ds['delta'][ds.step_mask()][:, 2]).mean()), rel=1e-4)
    assert metrics['ppe']['count'][0] == len(ds) and len(metrics['ppe']['ppe_pcom_error_mm']) == 8
    calibration = metrics['ppe']['spread']
    assert calibration['steps'] == ds.lengths.sum() and 0 <= calibration['within_1_sigma'] <= calibration['within_2_sigma']
    assert metrics['cap']['best_of_n']['steps'] == 5
    assert np.isfinite(metrics['cap']['nll']) and np.isfinite(metrics['cap']['uniform_nll'])
    assert '| rigid |' in (out / 'metrics.md').read_text()


def test_device_choice_is_resolved_or_refused(capsys):
    from push_planner.training.training import resolve_device
    assert resolve_device('cpu') == 'cpu'
    assert resolve_device('auto') == ('cuda' if torch.cuda.is_available() else 'cpu')
    with pytest.raises(ValueError, match='auto, cpu or cuda'):
        resolve_device('tpu')
    if not torch.cuda.is_available():
        with pytest.raises(SystemExit):
            train_fde.main(['--device', 'cuda'])
        assert 'torch sees no GPU' in capsys.readouterr().err


def test_saved_weights_reload_to_identical_outputs(tmp_path):
    torch.manual_seed(0)
    model = PPE(code=16)
    save_model(model, tmp_path / 'ppe.pt', {'code': 16}, {'epochs': 0}, {})
    loaded = load_model(PPE, tmp_path / 'ppe.pt')
    crops, feats = torch.rand(2, 3, 64, 64) > 0.5, torch.randn(2, 3, 10)
    model.eval()
    torch.testing.assert_close(model(crops, crops, feats)[0], loaded(crops, crops, feats)[0],
                               rtol=0, atol=0)


@pytest.fixture
def saved_fde(tmp_path):
    path = tmp_path / 'fde.pt'
    save_model(FDE(), path, {'hidden': 64}, {}, {})
    return path


def test_missing_weights_or_json_raise_weights_error(saved_fde, tmp_path):
    with pytest.raises(WeightsError, match='missing') as err:
        load_fde(tmp_path / 'nope.pt')
    assert err.value.path == tmp_path / 'nope.pt'
    saved_fde.with_suffix('.json').unlink()
    with pytest.raises(WeightsError, match='config file .* is missing'):
        load_fde(saved_fde)


@pytest.mark.parametrize('damage', ['truncate', 'garbage'])
def test_corrupted_weights_raise_weights_error(saved_fde, damage):
    data = saved_fde.read_bytes()
    saved_fde.write_bytes(data[:len(data) // 2] if damage == 'truncate' else b'\x00junk' * 100)
    with pytest.raises(WeightsError, match='truncated or corrupted'):
        load_fde(saved_fde)


def test_shape_mismatch_and_wrong_model_raise_weights_error(saved_fde):
    info = json.loads(saved_fde.with_suffix('.json').read_text())
    info['model_args'] = {'hidden': 32}
    saved_fde.with_suffix('.json').write_text(json.dumps(info))
    with pytest.raises(WeightsError,
                       match=r'net.0.weight has shape \(64, 11\), model expects \(32, 11\)'):
        load_fde(saved_fde)
    with pytest.raises(WeightsError, match='holds a FDE, not a PPE'):
        load_ppe(saved_fde)
