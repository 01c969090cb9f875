"""Compiled inner loops of `geometry.first_contacts` and `geometry.clear_starts` (numba).

Each loop does, pair by pair, the arithmetic the numpy algorithm did on arrays, in the same order
and without fast-math, so the results are the same floats (test_geometry_fast_paths compares
them with the plain algorithms). Numba compiles them on first use and caches the machine code
next to this file; the numpy versions spent most of their time creating arrays for a few
thousand (push, edge) pairs.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def first_hits(P, ne, u, elen, S, d, length, radius, bound):
    """Per push: (travel to the first offset edge met (inf: none), that edge, its parameter in
    [0, 1], travel to the first vertex disc met (inf: none), that vertex). Only the edges with a
    vertex within `bound` of the push line are tested (the others cannot be met); ties go to the
    lowest index."""
    n_push, n_edge = S.shape[0], P.shape[0]
    se = np.full(n_push, np.inf)
    sv = np.full(n_push, np.inf)
    ie = np.zeros(n_push, np.intp)
    iv = np.zeros(n_push, np.intp)
    t_edge = np.zeros(n_push)
    for i in range(n_push):
        sx, sy, dx, dy = S[i, 0], S[i, 1], d[i, 0], d[i, 1]
        offset = dy * sx - dx * sy
        h_next = dx * P[0, 1] - dy * P[0, 0] + offset
        for j in range(n_edge):
            k = j + 1 if j + 1 < n_edge else 0
            h, h_next = h_next, dx * P[k, 1] - dy * P[k, 0] + offset
            if (h > bound and h_next > bound) or (h < -bound and h_next < -bound):
                continue
            wx, wy = sx - P[j, 0], sy - P[j, 1]
            nx, ny = ne[j, 0], ne[j, 1]
            dn = dx * nx + dy * ny
            if dn < -1e-12:
                s = (radius - (wx * nx + wy * ny)) / dn
                if s >= 0:
                    te = ((wx + s * dx) * u[j, 0] + (wy + s * dy) * u[j, 1]) / elen[j]
                    if te >= 0 and te <= 1 and s < se[i]:
                        se[i], ie[i], t_edge[i] = s, j, te
            b = wx * dx + wy * dy
            disc = b * b - (wx * wx + wy * wy - radius * radius)
            if disc >= 0 and length[i] > 0:
                s = -b - math.sqrt(disc)
                if s >= 0 and s < sv[i]:
                    sv[i], iv[i] = s, j
    return se, ie, t_edge, sv, iv


@njit(cache=True)
def back_off(P, out, d, rows, clearance, step, n_steps):
    """Moves each of out[rows] back by step along -d until it is `clearance` from every point of
    P, testing at most n_steps positions; NaN where none is clear (in place)."""
    for r in rows:
        x, y = out[r, 0], out[r, 1]
        clear = False
        for _ in range(n_steps):
            nearest = np.inf
            for p in range(P.shape[0]):
                ex, ey = x - P[p, 0], y - P[p, 1]
                nearest = min(nearest, ex * ex + ey * ey)
            if not math.sqrt(nearest) < clearance:
                clear = True
                break
            x, y = x - step * d[r, 0], y - step * d[r, 1]
        out[r, 0], out[r, 1] = (x, y) if clear else (np.nan, np.nan)


def warm() -> None:
    """Compiles both kernels (or loads them from the cache) on a tiny case: nodes call it while
    they start, so that their first push is not delayed by it (1-2 s when nothing is cached)."""
    square = np.array([[0.0, 0.0], [0.01, 0.0], [0.01, 0.01], [0.0, 0.01]])
    normals = np.array([[0.0, -1.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]])
    ones, starts, d = np.ones(4), np.array([[-0.02, 0.005]]), np.array([[1.0, 0.0]])
    first_hits(square, normals, normals, ones, starts, d, np.ones(1), 0.005, 0.005)
    back_off(square, starts.copy(), d, np.zeros(1, np.intp), 0.005, 0.005, 2)
