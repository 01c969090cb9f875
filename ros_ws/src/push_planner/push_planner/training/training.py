"""What the four training entry points share: config base, argparse, seeding, the epoch loop."""
from __future__ import annotations

import argparse
import copy
import dataclasses
import pathlib
import time
from typing import Callable

import numpy as np
import torch
from torch import nn
from tqdm import tqdm

from push_planner.training.plots import save_learning_curve
from push_planner.models.weights import save_model


@dataclasses.dataclass
class TrainConfig:
    """Fields every trainer has; subclasses set the paper's lr and add their own."""

    data_dir: str = 'data/train'
    out_dir: str = 'models'
    epochs: int = 20
    batch_size: int = 64
    lr: float = 1e-3
    seed: int = 0
    max_sequences: int = 0  # 0: all
    val_frac: float = 0.1
    device: str = 'auto'    # auto | cpu | cuda; resolved at construction, so the .json records the one used

    def __post_init__(self):
        self.device = resolve_device(self.device)


def resolve_device(name: str) -> str:
    """'auto' -> 'cuda' when torch sees a GPU, else 'cpu'; 'cuda' without a GPU is an error."""
    if name == 'auto':
        return 'cuda' if torch.cuda.is_available() else 'cpu'
    if name not in ('cpu', 'cuda'):
        raise ValueError(f"device must be auto, cpu or cuda, got '{name}'")
    if name == 'cuda' and not torch.cuda.is_available():
        raise ValueError('device cuda: torch sees no GPU (torch.cuda.is_available() is false)')
    return name


def parse_config(cls, argv=None, description: str = ''):
    """An instance of the config dataclass cls from `--field-name value` flags."""
    parser = argparse.ArgumentParser(description=description)
    for f in dataclasses.fields(cls):
        parser.add_argument('--' + f.name.replace('_', '-'), dest=f.name, type=type(f.default),
                            default=f.default, help=f'default: {f.default}')
    try:
        return cls(**vars(parser.parse_args(argv)))
    except ValueError as error:
        parser.error(str(error))


def seed_everything(seed: int) -> np.random.Generator:
    torch.manual_seed(seed)
    np.random.seed(seed)
    return np.random.default_rng(seed)


def minibatches(n: int, batch_size: int, rng: np.random.Generator | None = None):
    """Index arrays covering range(n), shuffled when rng is given."""
    order = rng.permutation(n) if rng is not None else np.arange(n)
    for i in range(0, n, batch_size):
        yield order[i:i + batch_size]


def _mean_loss(loss_fn, n: int, batch_size: int) -> float:
    total = 0.0
    with torch.no_grad():
        for idx in minibatches(n, batch_size):
            total += float(loss_fn(idx)) * len(idx)
    return total / max(n, 1)


def fit(model: nn.Module, name: str, cfg: TrainConfig, model_args: dict,
        train_loss: Callable[[np.ndarray], torch.Tensor],
        val_loss: Callable[[np.ndarray], torch.Tensor], n_train: int, n_val: int,
        params=None, saved: nn.Module | None = None,
        final_metrics: Callable[[], dict] | None = None) -> dict:
    """Adam over `params` (default: all of model's), cfg.epochs epochs of minibatches.

    Keeps the state of `saved` (default: model) at the best validation loss, restores it, adds
    final_metrics() and writes <out_dir>/<name>.pt, <name>.json and <name>_curve.png.
    Returns the metrics dict.
    """
    saved = saved if saved is not None else model
    rng = seed_everything(cfg.seed)
    params = [p for p in (params if params is not None else model.parameters()) if p.requires_grad]
    optimiser = torch.optim.Adam(params, lr=cfg.lr)
    curves: dict[str, list[float]] = {'train': [], 'val': []}
    best, best_state, best_epoch = np.inf, copy.deepcopy(saved.state_dict()), 0
    start = time.perf_counter()
    progress = tqdm(range(cfg.epochs), desc=name, unit='epoch')
    for epoch in progress:
        model.train()
        total = 0.0
        for idx in minibatches(n_train, cfg.batch_size, rng):
            loss = train_loss(idx)
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            total += loss.item() * len(idx)
        model.eval()
        curves['train'].append(total / max(n_train, 1))
        curves['val'].append(_mean_loss(val_loss, n_val, cfg.batch_size) if n_val else np.nan)
        score = curves['val'][-1] if n_val else curves['train'][-1]
        if score < best:
            best, best_state, best_epoch = score, copy.deepcopy(saved.state_dict()), epoch + 1
        progress.set_postfix(train=f'{curves["train"][-1]:.4g}', val=f'{curves["val"][-1]:.4g}')
    seconds = time.perf_counter() - start
    saved.load_state_dict(best_state)
    model.eval()
    metrics = {'best_epoch': best_epoch, 'best_val_loss': float(best),
               'final_train_loss': curves['train'][-1] if curves['train'] else None,
               'n_train': n_train, 'n_val': n_val,
               'seconds_per_epoch': seconds / max(cfg.epochs, 1), 'curves': curves,
               'device': torch.cuda.get_device_name() if cfg.device == 'cuda' else 'cpu'}
    if final_metrics is not None:
        metrics.update(final_metrics())
    out = pathlib.Path(cfg.out_dir)
    save_model(saved, out / f'{name}.pt', model_args, dataclasses.asdict(cfg), metrics)
    save_learning_curve(curves, out / f'{name}_curve.png', f'{name}: loss per epoch')
    return metrics


def load_split(cfg: TrainConfig):
    """(train, val) PushDatasets, split by sequence with cfg.val_frac and cfg.seed."""
    from push_planner.training.dataset import PushDataset, split_by_sequence
    ds = PushDataset.load(cfg.data_dir, cfg.max_sequences or None)
    train_idx, val_idx = split_by_sequence(len(ds), cfg.val_frac, cfg.seed)
    return ds.subset(train_idx), ds.subset(val_idx)
