"""Pre-trains CAP's residual mask encoder as an autoencoder on the dataset's crops.

`train_encoder --data-dir data/train --epochs 10` writes models/encoder.{pt,json} (encoder only).
"""
from __future__ import annotations

import dataclasses
import json

import numpy as np
import torch

from push_planner.models.encoder import MaskAutoencoder
from push_planner.training.training import TrainConfig, fit, load_split, parse_config, seed_everything


@dataclasses.dataclass
class EncoderConfig(TrainConfig):
    lr: float = 1e-3
    epochs: int = 10
    width: int = 16
    code: int = 128
    max_masks: int = 200000  # crops and crop_nexts of real steps, sampled if there are more


def _mask_index(ds, max_masks: int, rng: np.random.Generator) -> np.ndarray:
    """(M, 3) (which: 0 crop / 1 crop_next, sequence, step) of real steps."""
    steps = ds.steps()
    index = np.concatenate([np.c_[np.zeros(len(steps), int), steps],
                            np.c_[np.ones(len(steps), int), steps]])
    if len(index) > max_masks:
        index = index[np.sort(rng.choice(len(index), max_masks, replace=False))]
    return index


def _masks(ds, index: np.ndarray, device: str) -> torch.Tensor:
    out = np.empty((len(index), 64, 64), bool)
    for which, key in enumerate(('crop', 'crop_next')):
        sel = index[:, 0] == which
        out[sel] = ds.crops(key, index[sel, 1], index[sel, 2])
    return torch.as_tensor(out).to(device)


def train(cfg: EncoderConfig) -> dict:
    """Fits the autoencoder (BCE) and saves its encoder as models/encoder.{pt,json}."""
    rng = seed_everything(cfg.seed)
    train_ds, val_ds = load_split(cfg)
    ti = _mask_index(train_ds, cfg.max_masks, rng)
    vi = _mask_index(val_ds, max(cfg.max_masks // 10, 1), rng)
    model = MaskAutoencoder(cfg.width, cfg.code).to(cfg.device)
    return fit(model, 'encoder', cfg, {'width': cfg.width, 'code': cfg.code},
               lambda idx: model.loss(_masks(train_ds, ti[idx], cfg.device)),
               lambda idx: model.loss(_masks(val_ds, vi[idx], cfg.device)),
               len(ti), len(vi), saved=model.encoder)


def main(argv=None):
    metrics = train(parse_config(EncoderConfig, argv, __doc__))
    print(json.dumps({k: v for k, v in metrics.items() if k != 'curves'}))


if __name__ == '__main__':
    main()
