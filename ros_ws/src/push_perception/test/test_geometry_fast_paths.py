"""The fast paths of the geometry give exactly what the plain algorithms give: first_contacts and
clear_starts screened, rotation IoUs without a bounds test per cell."""
import numpy as np
import pytest

from perception_synthetic import L_SHAPE, RECT, TRIANGLE, camera, place, polygon_mask
from push_perception.contract import PUSHER_RADIUS
from push_perception.geometry import _rotation_ious, clear_starts, first_contacts, mask_state

CAM = camera()
THIN = np.array([[-0.06, -0.004], [0.06, -0.004], [0.06, 0.004], [-0.06, 0.004]])


def dense_first_contacts(P, nrm, S, ends, radius=PUSHER_RADIUS):
    """Reference: every push against every edge and vertex (the unscreened algorithm)."""
    D = ends - S
    length = np.linalg.norm(D, axis=1)
    d = D / np.where(length > 0, length, 1.0)[:, None]
    E = np.roll(P, -1, axis=0) - P
    elen = np.maximum(np.linalg.norm(E, axis=1), 1e-12)
    u = E / elen[:, None]
    ne = np.stack([u[:, 1], -u[:, 0]], axis=1)
    wx, wy = S[:, None, 0] - P[None, :, 0], S[:, None, 1] - P[None, :, 1]
    dn = d[:, None, 0] * ne[None, :, 0] + d[:, None, 1] * ne[None, :, 1]
    wn = wx * ne[None, :, 0] + wy * ne[None, :, 1]
    with np.errstate(divide='ignore', invalid='ignore'):
        s_edge = (radius - wn) / dn
        te = ((wx + s_edge * d[:, None, 0]) * u[None, :, 0] + (wy + s_edge * d[:, None, 1]) * u[None, :, 1]) / elen
    s_edge = np.where((dn < -1e-12) & (s_edge >= 0) & (te >= 0) & (te <= 1), s_edge, np.inf)
    b = wx * d[:, None, 0] + wy * d[:, None, 1]
    disc = b * b - (wx * wx + wy * wy - radius * radius)
    s_vert = -b - np.sqrt(np.maximum(disc, 0.0))
    s_vert = np.where((disc >= 0) & (s_vert >= 0) & (length[:, None] > 0), s_vert, np.inf)
    rows = np.arange(len(S))
    ie, iv = np.argmin(s_edge, axis=1), np.argmin(s_vert, axis=1)
    se, sv = s_edge[rows, ie], s_vert[rows, iv]
    travel = np.minimum(se, sv)
    use_edge = se <= sv
    point = np.where(use_edge[:, None], S + np.where(np.isfinite(se), se, 0)[:, None] * d - radius * ne[ie], P[iv])

    def interp(idx, t):
        n = (1 - t)[:, None] * nrm[idx] + t[:, None] * nrm[(idx + 1) % len(nrm)]
        return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    normal = np.where(use_edge[:, None], interp(ie, np.clip(te[rows, ie], 0, 1)), nrm[iv])
    tc = np.clip((wx * u[None, :, 0] + wy * u[None, :, 1]) / elen, 0, 1)
    cx, cy = P[None, :, 0] + tc * E[None, :, 0], P[None, :, 1] + tc * E[None, :, 1]
    dist2 = (S[:, None, 0] - cx) ** 2 + (S[:, None, 1] - cy) ** 2
    ic = np.argmin(dist2, axis=1)
    a, bb = P[None], np.roll(P, -1, axis=0)[None]
    crosses = (a[..., 1] > S[:, None, 1]) != (bb[..., 1] > S[:, None, 1])
    with np.errstate(divide='ignore', invalid='ignore'):
        xi = a[..., 0] + (S[:, None, 1] - a[..., 1]) * (bb[..., 0] - a[..., 0]) / (bb[..., 1] - a[..., 1])
    inside = np.count_nonzero(crosses & (S[:, None, 0] < xi), axis=1) % 2 == 1
    overlaps = (dist2[rows, ic] < radius * radius) | inside
    travel[overlaps] = 0.0
    point[overlaps] = np.stack([cx[rows, ic], cy[rows, ic]], axis=1)[overlaps]
    normal[overlaps] = interp(ic, tc[rows, ic])[overlaps]
    touch = travel <= length
    point[~touch], normal[~touch], travel[~touch] = np.nan, np.nan, np.inf
    return touch, point, normal, travel, overlaps


def dense_clear_starts(P, starts, d, clearance, step=0.005, max_back=0.10):
    """Reference: the close starts against every contour point at every step back."""
    out = starts.copy()
    d = d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
    close = np.ones(len(out), dtype=bool)
    for _ in range(int(round(max_back / step)) + 1):
        gap = np.sqrt(((out[close, None, :] - P[None]) ** 2).sum(-1).min(axis=1))
        close[np.flatnonzero(close)[~(gap < clearance)]] = False
        if not close.any():
            return out
        out[close] -= step * d[close]
    out[close] = np.nan
    return out


def random_pushes(state, rng, n):
    """Starts around, on and inside the object (some of zero length), aimed near the VCOM."""
    radius = np.linalg.norm(state.contour - state.vcom, axis=1).max()
    ang = rng.uniform(-np.pi, np.pi, n)
    dist = rng.uniform(0.0, 2.5 * radius, n)
    starts = state.vcom + dist[:, None] * np.stack([np.cos(ang), np.sin(ang)], 1)
    starts[:20] = state.contour[rng.integers(0, len(state.contour), 20)]      # on the contour
    aims = state.vcom + rng.uniform(-1.2 * radius, 1.2 * radius, (n, 2))
    ends = starts + rng.uniform(0.0, 3.0, (n, 1)) * (aims - starts)
    ends[20:30] = starts[20:30]                                               # zero length
    return starts, ends


@pytest.mark.parametrize('shape', [L_SHAPE, RECT, TRIANGLE, THIN])
@pytest.mark.parametrize('seed', [0, 1, 2])
def test_screened_contacts_equal_the_dense_reference(shape, seed):
    rng = np.random.default_rng(seed)
    state = mask_state(polygon_mask(CAM, place(shape, *rng.uniform(-0.1, 0.1, 2), rng.uniform(-3, 3))), CAM)
    starts, ends = random_pushes(state, rng, 600)
    c = first_contacts(state.contour, state.normals, starts, ends)
    ref = dense_first_contacts(state.contour, state.normals, starts, ends)
    assert 0.2 < c.touch.mean() < 1.0 and c.start_overlaps.any()
    for got, want in zip((c.touch, c.point, c.normal, c.travel, c.start_overlaps), ref):
        np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize('shape', [L_SHAPE, THIN])
def test_screened_clear_starts_equal_the_dense_reference(shape):
    rng = np.random.default_rng(4)
    state = mask_state(polygon_mask(CAM, place(shape, 0.02, -0.01, 0.4)), CAM)
    starts, ends = random_pushes(state, rng, 400)
    dirs = ends - starts + 1e-3
    for clearance in (0.006, 0.012, 0.03):
        got = clear_starts(state.contour, starts, dirs, clearance)
        np.testing.assert_array_equal(got, dense_clear_starts(state.contour, starts, dirs, clearance))


def bounded_rotation_ious(crop_a, crop_b, angles):
    """Reference: every rotated cell of a tested against the bounds of b."""
    n = crop_a.shape[0]
    c = (n - 1) / 2.0
    ia, ja = np.nonzero(crop_a)
    b = crop_b > 0
    x, y = ja - c, c - ia
    cs, sn = np.cos(angles)[:, None], np.sin(angles)[:, None]
    j = np.rint(cs * x - sn * y + c).astype(np.intp)
    i = np.rint(c - (sn * x + cs * y)).astype(np.intp)
    ok = (i >= 0) & (i < n) & (j >= 0) & (j < n)
    hits = np.count_nonzero(b[np.where(ok, i, 0), np.where(ok, j, 0)] & ok, axis=1)
    return hits / np.maximum(len(ia) + int(b.sum()) - hits, 1)


@pytest.mark.parametrize('n', [9, 40, 71])
def test_rotation_ious_equal_the_bounded_reference(n):
    rng = np.random.default_rng(n)
    crop_a, crop_b = rng.random((n, n)) < 0.5, rng.random((n, n)) < 0.4   # cells up to the corners
    angles = rng.uniform(-np.pi, np.pi, 50)
    np.testing.assert_array_equal(_rotation_ious(crop_a, crop_b, 0.001, angles),
                                  bounded_rotation_ious(crop_a, crop_b, angles))
