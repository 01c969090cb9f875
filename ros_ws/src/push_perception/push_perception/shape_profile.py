"""The object's outline as seen from its VCOM: the farthest mask point along evenly spaced rays.

A push's outcome depends on more of the shape than its first contact and normal: where the
support lies (the lever arms of the table's friction) and how the outline curves where the pusher
slides along it. `crop_profiles` reads, from model crops (table-aligned, centred at the VCOM,
`geometry.table_crop`), the distance of the farthest inside cell along BINS rays from the centre
(the first ray along +x, counter-clockwise). `push_frame_samples` reads a profile at angles
measured from each push's direction, for an object turned by `turn` since its crop: a push and
its outcome turned together give the same samples, as the FDE's push frame needs.
"""
from __future__ import annotations

import math

import numpy as np

from push_perception.dataset_schema import CROP_RESOLUTION, CROP_SIZE
from push_perception.geometry import table_crop

BINS = 64                    # rays per profile
_STEP = CROP_RESOLUTION / 2  # m between the samples along a ray


def _ray_cells(size: int, resolution: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rows, cols) of the crop cell under each ray sample (BINS, S) and the samples' radii (S,)."""
    c = (size - 1) / 2.0
    radii = np.arange(1, int(c * resolution / _STEP) + 1) * _STEP
    angles = np.arange(BINS) * (2 * math.pi / BINS)
    x = np.cos(angles)[:, None] * radii[None]
    y = np.sin(angles)[:, None] * radii[None]
    cols = np.clip(np.rint(c + x / resolution), 0, size - 1).astype(np.intp)
    rows = np.clip(np.rint(c - y / resolution), 0, size - 1).astype(np.intp)
    return rows, cols, radii


def crop_profiles(crops, resolution: float = CROP_RESOLUTION) -> np.ndarray:
    """(N, BINS) float32: per crop (N, S, S) (nonzero = object) and ray, the radius (m) of the
    farthest sample inside the object, 0 where the ray meets none."""
    crops = np.asarray(crops)
    if crops.ndim == 2:
        crops = crops[None]
    size = crops.shape[-1]
    if crops.shape[-2] != size:
        raise ValueError(f'crops must be square, got {crops.shape[-2:]}')
    rows, cols, radii = _ray_cells(size, resolution)
    inside = crops[:, rows, cols] != 0                          # (N, BINS, S)
    last = inside.shape[-1] - 1 - np.argmax(inside[..., ::-1], axis=-1)
    return np.where(inside.any(-1), radii[last], 0.0).astype(np.float32)


def push_frame_samples(profiles, directions, k: int, turn=0.0) -> np.ndarray:
    """(N, k) float32: each profile (N, BINS) or one (BINS,) read at the angles 2 pi j / k
    (j = 0..k-1) from the push direction (N, 2), linearly between rays, on an object turned by
    `turn` (rad; scalar or (N,)) since its profile was taken."""
    d = np.asarray(directions, float)
    profiles = np.asarray(profiles, np.float32)
    heading = np.arctan2(d[:, 1], d[:, 0]) - np.asarray(turn, float)
    pos = ((heading[:, None] + np.arange(k) * (2 * math.pi / k)) / (2 * math.pi / BINS)) % BINS
    lo = np.floor(pos).astype(np.intp) % BINS
    hi = (lo + 1) % BINS
    t = (pos - np.floor(pos)).astype(np.float32)
    if profiles.ndim == 1:
        a, b = profiles[lo], profiles[hi]
    else:
        rows = np.arange(len(d))[:, None]
        a, b = profiles[rows, lo], profiles[rows, hi]
    return (a * (1 - t) + b * t).astype(np.float32)


def profile_of(mask, camera, vcom) -> np.ndarray:
    """(BINS,) the profile of a camera mask around its VCOM (through the model crop)."""
    return crop_profiles(table_crop(mask, camera, vcom, CROP_SIZE, CROP_RESOLUTION))[0]
