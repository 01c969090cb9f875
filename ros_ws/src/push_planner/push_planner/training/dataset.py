"""Loads a push dataset (the shard schema of docs/ARCHITECTURE.md) for training and evaluation.

Crops are held bit-packed (8 cells per byte along each row), so ~30k sequences of 8 steps with
two 64 x 64 crops each take ~250 MB; `crops()` unpacks just the steps a batch asks for.
"""
from __future__ import annotations

import pathlib

import numpy as np

from push_perception.dataset_schema import CROP_SIZE, T_MAX

FLOAT_KEYS = ('action', 'vcom', 'vcom_next', 'pcom', 'pcom_next', 'pose', 'pose_next',
              'contact', 'normal', 'area', 'delta')
CROP_KEYS = ('crop', 'crop_next')


def split_by_sequence(n: int, val_frac: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Shuffled sequence indices split into sorted (train, val); val has round(n * val_frac)
    sequences, at least 1 when n > 1."""
    order = np.random.default_rng(seed).permutation(n)
    n_val = int(round(n * val_frac))
    if n > 1 and val_frac > 0:
        n_val = min(max(n_val, 1), n - 1)
    return np.sort(order[n_val:]), np.sort(order[:n_val])


class PushDataset:
    """Sequences of pushes: float arrays (S, T, ...) by schema key, `lengths`, `objects` (S,)."""

    def __init__(self, arrays: dict[str, np.ndarray], lengths: np.ndarray, objects: np.ndarray,
                 packed_crops: dict[str, np.ndarray]):
        self.arrays = arrays
        self.lengths = lengths.astype(np.int64)
        self.objects = objects
        self._packed = packed_crops

    @classmethod
    def load(cls, data_dir, max_sequences: int | None = None) -> 'PushDataset':
        """Reads shard_*.npz in name order, stopping once max_sequences are read; data_dir may name
        several folders separated by commas, read one after the other."""
        shards = []
        for folder in str(data_dir).split(','):
            found = sorted(pathlib.Path(folder).glob('shard_*.npz'))
            if not found:
                raise FileNotFoundError(f'no shard_*.npz in {folder}')
            shards += found
        parts: dict[str, list] = {k: [] for k in FLOAT_KEYS + CROP_KEYS + ('len', 'object')}
        count = 0
        for path in shards:
            if max_sequences is not None and count >= max_sequences:
                break
            with np.load(path, allow_pickle=False) as shard:
                take = len(shard['len'])
                if max_sequences is not None:
                    take = min(take, max_sequences - count)
                for key in FLOAT_KEYS:
                    parts[key].append(shard[key][:take].astype(np.float32))
                for key in CROP_KEYS:
                    parts[key].append(np.packbits(shard[key][:take].astype(bool), axis=-1))
                parts['len'].append(shard['len'][:take])
                parts['object'].append(shard['object'][:take].astype(str))
            count += take
        cat = {k: np.concatenate(v) for k, v in parts.items()}
        return cls({k: cat[k] for k in FLOAT_KEYS}, cat['len'], cat['object'],
                   {k: cat[k] for k in CROP_KEYS})

    def __len__(self) -> int:
        return len(self.lengths)

    def __getitem__(self, key: str) -> np.ndarray:
        return self.arrays[key]

    def subset(self, seq_idx: np.ndarray) -> 'PushDataset':
        """The sequences seq_idx, in that order (copies)."""
        return PushDataset({k: v[seq_idx] for k, v in self.arrays.items()}, self.lengths[seq_idx],
                           self.objects[seq_idx], {k: v[seq_idx] for k, v in self._packed.items()})

    def step_mask(self) -> np.ndarray:
        """(S, T) bool: True on real steps, False on padding."""
        return np.arange(T_MAX)[None, :] < self.lengths[:, None]

    def steps(self) -> np.ndarray:
        """(K, 2) int (sequence, step) of every real step, sequence-major."""
        return np.argwhere(self.step_mask())

    def crops(self, key: str, s, t=None) -> np.ndarray:
        """Unpacked bool crops of key 'crop' | 'crop_next' at index s (and t): (..., 64, 64)."""
        packed = self._packed[key][s] if t is None else self._packed[key][s, t]
        return np.unpackbits(packed, axis=-1, count=CROP_SIZE).astype(bool)
