"""Timing of training and inference, one JSON line {"name", "value", "unit"} per number.

`bench_models [--sequences 2000] [--threads 1]`: writes a synthetic dataset of that many sequences
(push_planner.training.synthetic_data, 3..8 steps each) to a temporary folder, trains each model for one
epoch on it (10 % held out), then times inference on CPU with untrained-size models: CAP sampling
of 500 actions (after the encoder pass, timed apart), FDE on 500 candidates (alone, and with
first_contacts + fde_features on a 64-cell crop contour as the planner would run it), and one
PpeTracker.update. Inference times are medians over repeats.
"""
from __future__ import annotations

import argparse
import pathlib
import tempfile
import time

import numpy as np
import torch

from push_perception.cli import parse_strict
from push_planner.training import train_cap, train_encoder, train_fde, train_ppe
from push_planner.models.cap import load_cap
from push_planner.training.dataset import PushDataset
from push_planner.models.fde import load_fde
from push_planner.planning.costs import change_cost
from push_planner.models.ppe import PpeTracker, load_ppe
from push_planner.training.synthetic_data import write_synthetic_dataset
from push_planner.bench.emit import emit as _emit


def _median_ms(fn, repeats: int = 50) -> float:
    fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return 1000 * float(np.median(times))


def _train_all(data: pathlib.Path, models: pathlib.Path, n: int) -> None:
    common = dict(data_dir=str(data), out_dir=str(models), epochs=1)
    for name, module, cfg in (
            ('fde', train_fde, train_fde.FdeConfig(**common)),
            ('ppe', train_ppe, train_ppe.PpeConfig(**common)),
            ('encoder', train_encoder, train_encoder.EncoderConfig(**common)),
            ('cap', train_cap, train_cap.CapConfig(**common, encoder=str(models / 'encoder.pt')))):
        start = time.perf_counter()
        metrics = module.train(cfg)
        _emit(f'train_{name}_epoch_{n}seq', metrics['seconds_per_epoch'], 's')
        if name == 'cap':
            _emit(f'train_cap_total_1epoch_with_feature_precompute_{n}seq',
                  time.perf_counter() - start, 's')


def _inference(data: pathlib.Path, models: pathlib.Path) -> None:
    from push_perception.geometry import fde_features, first_contacts, mask_state
    from push_planner.planning.stage2 import predict_changes
    from push_planner.training.model_metrics import crop_camera
    ds = PushDataset.load(data, 1)
    vcom, pcom = ds['vcom'][0, 0], ds['pcom'][0, 0]
    crop, goal = ds.crops('crop', 0, 0), ds.crops('crop_next', 0, 0)
    cap, fde, ppe = (load_cap(models / 'cap.pt'), load_fde(models / 'fde.pt'),
                     load_ppe(models / 'ppe.pt'))
    masks = torch.as_tensor(np.stack([crop, goal]))
    feats = cap.encode(masks)
    pcom_rel = torch.as_tensor(pcom - vcom)[None]
    _emit('cap_encoder_pass_2_crops', _median_ms(lambda: cap.encoder.frozen(masks)), 'ms')
    _emit('cap_sample_500_after_encoder',
          _median_ms(lambda: cap.sample_from_features(feats[:1], feats[1:], pcom_rel, 500)), 'ms')
    rel = cap.sample_from_features(feats[:1], feats[1:], pcom_rel, 500) + np.tile(vcom, 2)
    x = torch.as_tensor(fde_features(rel[:, 2:], rel[:, :2], np.tile([1.0, 0.0], (500, 1)), vcom, pcom,
                                     ds['area'][0, 0]))
    with torch.no_grad():
        _emit('fde_500_candidates', _median_ms(lambda: fde(x)), 'ms')
    state = mask_state(crop.astype(np.uint8) * 255, crop_camera(vcom))

    def score():
        hit = first_contacts(state.contour, state.normals, rel[:, :2], rel[:, 2:])
        return change_cost(predict_changes(fde, rel[:, 2:], np.nan_to_num(hit.point), np.nan_to_num(hit.normal),
                                           vcom, pcom, state.area), np.zeros(3))
    _emit('fde_500_candidates_with_first_contacts', _median_ms(score, 20), 'ms')
    tracker = PpeTracker(ppe)
    a = ds.arrays
    _emit('ppe_update', _median_ms(lambda: tracker.update(
        crop, goal, a['action'][0, 0], vcom, a['vcom_next'][0, 0], a['contact'][0, 0],
        a['normal'][0, 0])), 'ms')


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--sequences', type=int, default=2000)
    parser.add_argument('--threads', type=int, default=1, help='torch CPU threads')
    args = parse_strict(parser, argv)
    torch.set_num_threads(args.threads)
    with tempfile.TemporaryDirectory() as tmp:
        data, models = pathlib.Path(tmp) / 'data', pathlib.Path(tmp) / 'models'
        start = time.perf_counter()
        write_synthetic_dataset(data, args.sequences)
        _emit(f'synthetic_dataset_{args.sequences}seq', time.perf_counter() - start, 's')
        _emit('torch_threads', args.threads, 'threads')
        _train_all(data, models, args.sequences)
        _inference(data, models)


if __name__ == '__main__':
    main()
