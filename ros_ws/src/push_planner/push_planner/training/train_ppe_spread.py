"""Trains the PPE's own uncertainty: `train_ppe_spread --data-dir data/spread --models-dir models`.

The PPE's estimate stays as trained (`train_ppe`); only its spread head learns, by the negative
log-likelihood (`ppe.spread_nll`) of the estimate's errors, from LSTM outputs computed once. The
data must be sequences the PPE was not trained on (make models generates them with their own
seed): on its own training sequences its errors are smaller than on new ones, and the spread
would be too. `spread_prior` becomes the training split's RMS distance of the PCOM from the VCOM
before any push, per axis. Rewrites models/ppe.pt and adds a `spread` entry (config,
validation calibration, wall time) to the config and metrics of models/ppe.json.
"""
from __future__ import annotations

import dataclasses
import json
import pathlib
import time

import numpy as np
import torch

from push_planner.models.ppe import CM, PPE, spread_calibration, spread_nll, step_outputs
from push_planner.models.weights import load_model, read_info, save_model
from push_planner.training.training import load_split, minibatches, parse_config, seed_everything


@dataclasses.dataclass
class SpreadConfig:
    data_dir: str = 'data/spread'
    models_dir: str = 'models'
    max_sequences: int = 0      # 0: all
    epochs: int = 40
    batch_size: int = 1024
    lr: float = 3e-3
    seed: int = 0
    val_frac: float = 0.1


def prior_spread(ds) -> float:
    """RMS per axis (cm) of PCOM - VCOM before the first push of each sequence."""
    a = ds.arrays
    d = (np.asarray(a['pcom'][:, 0]) - np.asarray(a['vcom'][:, 0])) * CM
    return float(np.sqrt((d ** 2).sum(1).mean() / 2))


def train(cfg: SpreadConfig) -> dict:
    rng = seed_everything(cfg.seed)
    path = pathlib.Path(cfg.models_dir) / 'ppe.pt'
    info = read_info(path)
    model = load_model(PPE, path)
    train_ds, val_ds = load_split(cfg)
    start = time.perf_counter()
    out, err2, _ = step_outputs(model, train_ds)
    val_out, val_err2, _ = step_outputs(model, val_ds)
    encoded = time.perf_counter()
    head = model.spread
    optimiser = torch.optim.Adam(head.parameters(), lr=cfg.lr)
    best, best_state, curve = np.inf, None, []
    for _ in range(cfg.epochs):
        for idx in minibatches(len(out), cfg.batch_size, rng):
            loss = spread_nll(model.log_spread(out[idx]), err2[idx])
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
        with torch.no_grad():
            val = float(spread_nll(model.log_spread(val_out), val_err2))
        curve.append(val)
        if val < best:
            best, best_state = val, {k: v.clone() for k, v in head.state_dict().items()}
    per_epoch = (time.perf_counter() - encoded) / cfg.epochs
    head.load_state_dict(best_state)
    model.spread_prior.fill_(prior_spread(train_ds))
    model.eval()
    metrics = {'val_nll_curve': curve, 'best_epoch': int(np.argmin(curve)) + 1,
               'spread_prior_mm': 10 * float(model.spread_prior), 'train_steps': int(len(out)),
               'val': spread_calibration(model, val_ds), 'encode_seconds': encoded - start,
               'seconds_per_epoch': per_epoch}
    config = {**info['config'], 'spread': dataclasses.asdict(cfg)}
    save_model(model, path, info['model_args'], config, {**info['metrics'], 'spread': metrics})
    return metrics


def main(argv=None):
    metrics = train(parse_config(SpreadConfig, argv, __doc__))
    print(json.dumps({k: v for k, v in metrics.items() if k != 'val_nll_curve'}))


if __name__ == '__main__':
    main()
