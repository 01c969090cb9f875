"""A small synthetic push dataset in the exact shard schema, for tests and benchmarks.

Objects are random convex polygons; a push hits a random edge point within 25 degrees of its
inward normal and moves the object by a toy rule: the object turns about its PCOM in proportion to
the push's moment about the PCOM and translates 2 cm along the push. No physics: it exists so
that the models have a learnable signal and the code paths run without the simulator.
"""
from __future__ import annotations

import json
import pathlib

import cv2
import numpy as np

from push_perception.dataset_schema import CROP_RESOLUTION, CROP_SIZE, T_MAX


def _rot(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s], [s, c]])


def _centroid_area(poly: np.ndarray) -> tuple[np.ndarray, float]:
    x, y = poly[:, 0], poly[:, 1]
    cross = x * np.roll(y, -1) - np.roll(x, -1) * y
    area = cross.sum() / 2
    cx = ((x + np.roll(x, -1)) * cross).sum() / (6 * area)
    cy = ((y + np.roll(y, -1)) * cross).sum() / (6 * area)
    return np.array([cx, cy]), float(area)


def render_crop(poly: np.ndarray, center: np.ndarray) -> np.ndarray:
    """(64, 64) bool crop of a table-frame polygon: row 0 is +y, columns grow with +x."""
    col = (poly[:, 0] - center[0]) / CROP_RESOLUTION + (CROP_SIZE - 1) / 2
    row = (CROP_SIZE - 1) / 2 - (poly[:, 1] - center[1]) / CROP_RESOLUTION
    pts = np.round(np.stack([col, row], axis=1) * 16).astype(np.int32)
    img = np.zeros((CROP_SIZE, CROP_SIZE), np.uint8)
    cv2.fillPoly(img, [pts], 1, lineType=cv2.LINE_8, shift=4)
    return img.astype(bool)


def _random_object(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Convex CCW polygon (object frame, centroid at the origin) and its PCOM offset."""
    k = int(rng.integers(3, 7))
    angles = np.linspace(0, 2 * np.pi, k, endpoint=False) + rng.uniform(-0.3, 0.3, k)
    axes = rng.uniform(0.03, 0.06, 2)
    poly = np.stack([axes[0] * np.cos(angles), axes[1] * np.sin(angles)], axis=1)
    poly -= _centroid_area(poly)[0]
    lo, hi = poly.min(0), poly.max(0)
    return poly, rng.uniform(lo, hi) * 0.6


def _random_push(poly: np.ndarray, rng: np.random.Generator):
    """(start, end, contact, outward normal) of a push onto a random edge point."""
    edges = np.roll(poly, -1, axis=0) - poly
    lengths = np.linalg.norm(edges, axis=1)
    i = rng.choice(len(poly), p=lengths / lengths.sum())
    contact = poly[i] + rng.uniform(0.15, 0.85) * edges[i]
    normal = np.array([edges[i, 1], -edges[i, 0]]) / lengths[i]
    direction = _rot(rng.uniform(-0.44, 0.44)) @ -normal
    start = contact - direction * rng.uniform(0.03, 0.05)
    return start, contact + 0.025 * direction, contact, normal, direction


def _sequence(rng: np.random.Generator) -> dict[str, np.ndarray]:
    body, pcom_offset = _random_object(rng)
    pose = np.array([*rng.uniform(-0.2, 0.2, 2), rng.uniform(-np.pi, np.pi)])
    n = int(rng.integers(3, T_MAX + 1))
    out = {k: np.zeros((T_MAX, d), np.float32) for k, d in
           [('action', 4), ('vcom', 2), ('vcom_next', 2), ('pcom', 2), ('pcom_next', 2),
            ('pose', 3), ('pose_next', 3), ('contact', 2), ('normal', 2), ('delta', 3)]}
    out['area'] = np.zeros(T_MAX, np.float32)
    out['crop'] = np.zeros((T_MAX, CROP_SIZE, CROP_SIZE), bool)
    out['crop_next'] = np.zeros_like(out['crop'])
    for t in range(n):
        poly = body @ _rot(pose[2]).T + pose[:2]
        vcom, area = _centroid_area(poly)
        pcom = pose[:2] + _rot(pose[2]) @ pcom_offset
        start, end, contact, normal, direction = _random_push(poly, rng)
        arm = contact - pcom
        dyaw = 8.0 * (arm[0] * direction[1] - arm[1] * direction[0]) * rng.uniform(0.8, 1.2)
        shift = 0.02 * direction * rng.uniform(0.8, 1.2)
        new_xy = pcom + _rot(dyaw) @ (pose[:2] - pcom) + shift
        pose_next = np.array([*new_xy, pose[2] + dyaw])
        poly_next = body @ _rot(pose_next[2]).T + pose_next[:2]
        vcom_next = _centroid_area(poly_next)[0]
        values = dict(action=np.r_[start, end], vcom=vcom, vcom_next=vcom_next, pcom=pcom,
                      pcom_next=new_xy + _rot(pose_next[2]) @ pcom_offset, pose=pose,
                      pose_next=pose_next, contact=contact, normal=normal,
                      delta=np.r_[vcom_next - vcom, dyaw], area=area,
                      crop=render_crop(poly, vcom), crop_next=render_crop(poly_next, vcom))
        for key, value in values.items():
            out[key][t] = value
        pose = pose_next
    out['len'] = np.int16(n)
    out['object'] = f'poly{len(body)}'
    return out


def write_synthetic_dataset(out_dir, n_sequences: int, shard_size: int = 256,
                            seed: int = 0) -> pathlib.Path:
    """Writes shard_00000.npz ... and meta.json under out_dir; returns out_dir."""
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for k, first in enumerate(range(0, n_sequences, shard_size)):
        rng = np.random.default_rng(seed * 100003 + k)
        seqs = [_sequence(rng) for _ in range(min(shard_size, n_sequences - first))]
        shard = {key: np.stack([s[key] for s in seqs]) for key in seqs[0]}
        shard['object'] = shard['object'].astype(str)
        np.savez_compressed(out / f'shard_{k:05d}.npz', **shard)
    (out / 'meta.json').write_text(json.dumps(
        {'generator': 'push_planner.training.synthetic_data', 'n_sequences': n_sequences,
         'shard_size': shard_size, 'seed': seed}))
    return out
