"""Seeded random object outlines, as an object YAML for `datagen --objects`: shapes to learn from.

Nine training objects are too few for a model that reads the outline (docs/ARCHITECTURE.md,
"Inputs that carry the shape"). Every other outline is smooth, a radius 1 + sum_k a_k cos(k t +
p_k) over k = 1..3 sampled at 28 angles (in three of ten cut by a straight chord, as a half disk
is), the others polygons of 3 to 8 vertices at random angles (no gap wider than 0.8 pi, so the
object stays fat); each is star-shaped about the origin (so simple, and counter-clockwise),
squeezed to an aspect of 0.45-1, scaled to 6-14 cm across, 3-5 cm high, 0.2-0.6 kg, friction
0.45-0.55, the PCOM drawn per episode as for the library.

    python -m push_sim.outlines --count 200 --seed 7 --out data/outlines.yaml
"""
from __future__ import annotations

import argparse
import math

import numpy as np
import yaml

SMOOTH_POINTS = 28


def _smooth(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    t = np.linspace(0.0, 2 * math.pi, SMOOTH_POINTS, endpoint=False)
    r = np.ones_like(t)
    for k in (1, 2, 3):
        r += rng.uniform(0.0, 0.35 / k) * np.cos(k * t + rng.uniform(0.0, 2 * math.pi))
    if rng.random() < 0.3:
        chord = rng.uniform(0.2, 0.7)
        r = np.where(r * np.cos(t) > chord, chord / np.maximum(np.cos(t), 1e-6), r)
    return t, r


def _polygon(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    k = int(rng.integers(3, 9))
    while True:
        t = np.sort(rng.uniform(0.0, 2 * math.pi, k))
        if np.diff(np.r_[t, t[0] + 2 * math.pi]).max() <= 0.8 * math.pi:
            return t, rng.uniform(0.4, 1.0, k)


def random_outlines(count: int, seed: int) -> list[dict]:
    """`count` object dicts of the YAML schema (docs/INTERFACES.md), the same for the same seed."""
    rng = np.random.default_rng(seed)
    objects = []
    for i in range(count):
        t, r = _smooth(rng) if i % 2 == 0 else _polygon(rng)
        r = np.clip(r, 0.15, None)
        p = np.column_stack([r * np.cos(t), r * np.sin(t) * rng.uniform(0.45, 1.0)])
        p *= rng.uniform(0.06, 0.14) / (p.max(0) - p.min(0)).max()
        objects.append({'name': f'outline_{i:03d}', 'shape': 'polygon', 'vertices': np.round(p, 5).tolist(),
                        'height': round(float(rng.uniform(0.03, 0.05)), 3),
                        'mass': round(float(rng.uniform(0.2, 0.6)), 2),
                        'friction': round(float(rng.uniform(0.45, 0.55)), 2), 'pcom': 'random'})
    return objects


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--count', type=int, default=200)
    parser.add_argument('--seed', type=int, default=7)
    parser.add_argument('--out', required=True, help='object YAML to write')
    args = parser.parse_args(argv)
    if args.count < 1:
        parser.error('--count must be at least 1')
    with open(args.out, 'w') as f:
        yaml.safe_dump({'objects': random_outlines(args.count, args.seed)}, f, default_flow_style=None,
                       sort_keys=False)


if __name__ == '__main__':
    main()
