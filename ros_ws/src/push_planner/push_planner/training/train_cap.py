"""Trains CAP's mixture head on the frozen, pre-trained encoder (run train_encoder first).

`train_cap --data-dir data/train --encoder models/encoder.pt --epochs 30` writes
models/cap.{pt,json} (the encoder's weights included). Encoder features are computed once
per dataset.
"""
from __future__ import annotations

import dataclasses
import json

import numpy as np
import torch

from push_planner.models.cap import CAP, dataset_targets, encode_steps, uniform_nll
from push_planner.models.encoder import MaskEncoder
from push_planner.training.training import TrainConfig, fit, load_split, parse_config, seed_everything
from push_planner.models.weights import load_model

@dataclasses.dataclass
class CapConfig(TrainConfig):
    lr: float = 1e-3
    epochs: int = 30
    encoder: str = 'models/encoder.pt'
    components: int = 5
    hidden: int = 256


def _inputs(model: CAP, ds, device: str):
    steps = ds.steps()
    f_crop, f_next = encode_steps(model.encode, ds, steps)
    pcom, action = dataset_targets(ds, steps)
    return [torch.as_tensor(a).to(device) for a in (f_crop, f_next, pcom, action)]


def train(cfg: CapConfig) -> dict:
    """Fits the mixture head by NLL (eq. 3) and writes models/cap.{pt,json}."""
    seed_everything(cfg.seed)
    encoder = load_model(MaskEncoder, cfg.encoder)
    width, code = encoder.width, encoder.code
    args = {'width': width, 'code': code, 'components': cfg.components, 'hidden': cfg.hidden}
    model = CAP(**args)
    model.encoder.load_state_dict(encoder.state_dict())
    model.to(cfg.device).eval()
    train_ds, val_ds = load_split(cfg)
    tr, va = _inputs(model, train_ds, cfg.device), _inputs(model, val_ds, cfg.device)

    def loss_on(f_crop, f_next, pcom, action):
        return lambda idx: CAP.nll(model.mixture(f_crop[idx], f_next[idx], pcom[idx]),
                                   action[idx]).mean()

    def final():
        a_tr, a_va = tr[3].cpu().numpy(), va[3].cpu().numpy()
        lo, hi = np.minimum(a_tr.min(0), a_va.min(0)), np.maximum(a_tr.max(0), a_va.max(0))
        return {'uniform_val_nll': uniform_nll(a_va, lo, hi),
                'action_box_m': [lo.tolist(), hi.tolist()]}

    return fit(model, 'cap', cfg, args, loss_on(*tr), loss_on(*va), len(tr[0]), len(va[0]),
               params=model.head.parameters(), final_metrics=final)


def main(argv=None):
    metrics = train(parse_config(CapConfig, argv, __doc__))
    print(json.dumps({k: v for k, v in metrics.items() if k != 'curves'}))


if __name__ == '__main__':
    main()
