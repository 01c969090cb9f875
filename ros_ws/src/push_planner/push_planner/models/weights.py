"""Saving and loading model weights: `<name>.pt` (a state_dict) beside `<name>.json`.

The json holds the model class name, its constructor arguments, the training config and the
final metrics. Loading uses `torch.load(..., weights_only=True)`: a weights file is data.
"""
from __future__ import annotations

import json
import os
import pathlib

import torch
from torch import nn


class WeightsError(Exception):
    """A weights file or its json is missing, unreadable, or does not fit the model."""

    def __init__(self, path, problem: str):
        super().__init__(f'cannot load weights {path}: {problem}')
        self.path = pathlib.Path(path)
        self.problem = problem


def info_path(path) -> pathlib.Path:
    return pathlib.Path(path).with_suffix('.json')


def save_model(model: nn.Module, path, model_args: dict, config: dict, metrics: dict) -> None:
    """Writes path (.pt) and its .json atomically (temporary file, then rename)."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    info = {'model': type(model).__name__, 'model_args': model_args, 'config': config,
            'metrics': metrics}
    tmp = path.with_suffix('.pt.tmp')
    torch.save({k: v.detach().cpu() for k, v in model.state_dict().items()}, tmp)
    os.replace(tmp, path)
    tmp = path.with_suffix('.json.tmp')
    tmp.write_text(json.dumps(info, indent=2, default=str))
    os.replace(tmp, info_path(path))


def read_info(path) -> dict:
    """The json beside weights file `path`."""
    jpath = info_path(path)
    if not jpath.is_file():
        raise WeightsError(path, f'config file {jpath} is missing')
    try:
        info = json.loads(jpath.read_text())
    except (OSError, ValueError) as err:
        raise WeightsError(path, f'config file {jpath} is not valid json ({err})') from err
    for key in ('model', 'model_args'):
        if key not in info:
            raise WeightsError(path, f'config file {jpath} has no "{key}"')
    return info


def load_state(path) -> dict[str, torch.Tensor]:
    """The state_dict in `path`, loaded as data only."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise WeightsError(path, 'file is missing')
    try:
        state = torch.load(path, map_location='cpu', weights_only=True)
    except Exception as err:  # torch raises several types for truncated or corrupted files
        raise WeightsError(path, f'file is truncated or corrupted ({type(err).__name__}: {err})') \
            from err
    if not isinstance(state, dict) or not all(isinstance(v, torch.Tensor) for v in state.values()):
        raise WeightsError(path, 'file does not hold a state_dict of tensors')
    return state


def check_fits(model: nn.Module, state: dict, path) -> None:
    """Raises WeightsError naming the missing, unexpected or mis-shaped keys."""
    own = model.state_dict()
    problems = [f'missing {k}' for k in own if k not in state]
    problems += [f'unexpected {k}' for k in state if k not in own]
    problems += [f'{k} has shape {tuple(state[k].shape)}, model expects {tuple(v.shape)}'
                 for k, v in own.items() if k in state and state[k].shape != v.shape]
    if problems:
        more = f' (+{len(problems) - 5} more)' if len(problems) > 5 else ''
        raise WeightsError(path, 'does not fit the model: ' + '; '.join(problems[:5]) + more)


def load_model(cls: type[nn.Module], path) -> nn.Module:
    """Builds cls(**model_args) from the json, loads the weights, returns it in eval mode."""
    info = read_info(path)
    if info['model'] != cls.__name__:
        raise WeightsError(path, f'holds a {info["model"]}, not a {cls.__name__}')
    model = cls(**info['model_args'])
    state = load_state(path)
    check_fits(model, state, path)
    model.load_state_dict(state)
    return model.eval()


def models_dir() -> pathlib.Path:
    """$PUSH_MODELS_DIR, else <repository>/models found from this file (source or symlink install)."""
    env = os.environ.get('PUSH_MODELS_DIR')
    if env:
        return pathlib.Path(env)
    return pathlib.Path(__file__).resolve().parents[5] / 'models'


def default_model_path(name: str) -> str:
    return str(models_dir() / name)
