"""Trains the PPE on push sequences: `train_ppe --data-dir data/train --epochs 30`."""
from __future__ import annotations

import dataclasses
import json

from push_planner.models.ppe import PPE, dataset_batch, errors_by_step, weighted_mse
from push_planner.training.training import TrainConfig, fit, load_split, parse_config, seed_everything


@dataclasses.dataclass
class PpeConfig(TrainConfig):
    lr: float = 1e-3
    epochs: int = 30
    code: int = 32
    hidden: int = 64
    fc: int = 32


def train(cfg: PpeConfig) -> dict:
    """Fits the PPE with equation (4) and writes models/ppe.{pt,json}."""
    seed_everything(cfg.seed)
    train_ds, val_ds = load_split(cfg)
    args = {'code': cfg.code, 'hidden': cfg.hidden, 'fc': cfg.fc}
    model = PPE(**args).to(cfg.device)

    def loss_on(ds):
        def loss(idx):
            crop, crop_next, feats, target, mask = dataset_batch(ds, idx, cfg.device)
            return weighted_mse(model(crop, crop_next, feats)[0], target, mask)
        return loss

    return fit(model, 'ppe', cfg, args, loss_on(train_ds), loss_on(val_ds),
               len(train_ds), len(val_ds),
               final_metrics=lambda: {'val_by_step': errors_by_step(model.cpu(), val_ds)})


def main(argv=None):
    metrics = train(parse_config(PpeConfig, argv, __doc__))
    print(json.dumps({k: v for k, v in metrics.items() if k != 'curves'}))


if __name__ == '__main__':
    main()
