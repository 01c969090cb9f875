"""Stage-2 pushes shorter than the FDE's convention: gentle final corrections for a tight goal region.

The FDE predicts a push that ends `forward` (2.5 cm) beyond its first contact, and such a push
turns an object by 17-18 deg RMS (`bench_fde_shapes`): near a 3 deg goal the look-ahead could
only overshoot, back and forth. A push along the same line that stops at a share s of that travel is predicted as s times
the full push's change (the object's motion under a steady contact is a constant twist, so its
change grows with the pusher's travel; the push memory and the closed loop take up what that
misses). `shortened` adds, to the look-ahead's root pushes, copies that stop at 1/2, 1/4, ... of
the travel; the look-ahead then weighs them like any other push (one push each), so it takes a
short one only where it reaches the target region in fewer pushes.

What the push memory and the PCOM fit learn from a short push is scaled back to the full
length (its observed change divided by s), so both keep modelling the FDE's convention.
"""
from __future__ import annotations

import numpy as np

from push_perception.geometry import first_contacts

FULL = 1.0 - 1e-9        # shares at or above this are full-length pushes


def _unit(starts, ends) -> np.ndarray:
    d = np.asarray(ends, float) - np.asarray(starts, float)
    return d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)


def shortened(roots: tuple, halvings: int, forward: float) -> tuple:
    """The roots (starts, ends, contacts, normals) of full-length pushes followed by copies of
    them whose pusher stops 1/2, 1/4, ... (`halvings` copies) of `forward` beyond its first touch."""
    starts, ends, contacts, normals = (np.asarray(a, float) for a in roots)
    u = _unit(starts, ends)
    parts = [(starts, ends, contacts, normals)]
    for k in range(1, halvings + 1):
        parts.append((starts, ends - (1.0 - 0.5 ** k) * forward * u, contacts, normals))
    return tuple(np.concatenate(p) for p in zip(*parts))


def travel_share(contour, normals, starts, ends, forward: float) -> np.ndarray:
    """(N,) how far each push moves its pusher beyond the first touch of the contour, as a share
    of `forward`, in [0, 1] (0 for a push that does not touch)."""
    starts, ends = np.atleast_2d(np.asarray(starts, float)), np.atleast_2d(np.asarray(ends, float))
    c = first_contacts(contour, normals, starts, ends)
    beyond = np.linalg.norm(ends - starts, axis=1) - c.travel
    return np.where(c.touch, np.clip(beyond / forward, 0.0, 1.0), 0.0)


def full_length(starts, ends, share: np.ndarray, forward: float) -> np.ndarray:
    """The ends of the full-length pushes along the same lines (the given end where a push is
    full length already)."""
    ends = np.atleast_2d(np.asarray(ends, float))
    short = share < FULL
    return np.where(short[:, None], ends + ((1.0 - share) * forward)[:, None] * _unit(starts, ends), ends)


def scaled(changes: np.ndarray, share: np.ndarray) -> np.ndarray:
    """(N, 3) full-length changes scaled to the pushes' shares (unchanged rows at full length)."""
    changes = np.asarray(changes, float)
    return np.where((share < FULL)[:, None], changes * share[:, None], changes)
