"""Trains the FDE on a push dataset: `train_fde --data-dir data/train --epochs 50 [--frame push]`."""
from __future__ import annotations

import dataclasses
import json

import torch

from push_planner.models.fde import FDE, FRAMES, dataset_features, delta_errors
from push_planner.training.training import TrainConfig, fit, load_split, parse_config, seed_everything


@dataclasses.dataclass
class FdeConfig(TrainConfig):
    lr: float = 1e-4
    epochs: int = 50
    hidden: int = 64
    frame: str = 'table'    # 'table' | 'push': where the network works (models/fde.py)
    shape_samples: int = 0  # outline profile samples from the push direction added to the inputs

    def __post_init__(self):
        super().__post_init__()
        if self.frame not in FRAMES:
            raise ValueError(f'--frame must be one of {FRAMES}, got {self.frame!r}')


def _tensors(ds, shape_samples: int):
    steps = ds.steps()
    x = dataset_features(ds, steps, shape_samples)
    y = ds['delta'][steps[:, 0], steps[:, 1]]
    return torch.as_tensor(x), torch.as_tensor(y)


def train(cfg: FdeConfig) -> dict:
    """Fits the FDE (normalisation from the training split) and writes models/fde.{pt,json}."""
    seed_everything(cfg.seed)
    train_ds, val_ds = load_split(cfg)
    (xt, yt), (xv, yv) = _tensors(train_ds, cfg.shape_samples), _tensors(val_ds, cfg.shape_samples)
    model = FDE(cfg.hidden, cfg.frame, cfg.shape_samples)
    model.set_normalisation(xt.numpy(), yt.numpy())
    model.to(cfg.device)
    xt, yt, xv, yv = (a.to(cfg.device) for a in (xt, yt, xv, yv))

    def final():
        with torch.no_grad():
            return {'val_errors': delta_errors(model(xv).cpu().numpy(), yv.cpu().numpy())}

    return fit(model, 'fde', cfg, {'hidden': cfg.hidden, 'frame': cfg.frame, 'shape_samples': cfg.shape_samples},
               lambda idx: model.loss(xt[idx], yt[idx]), lambda idx: model.loss(xv[idx], yv[idx]),
               len(xt), len(xv), final_metrics=final)


def main(argv=None):
    metrics = train(parse_config(FdeConfig, argv, __doc__))
    print(json.dumps({k: v for k, v in metrics.items() if k != 'curves'}))


if __name__ == '__main__':
    main()
