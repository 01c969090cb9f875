"""Pushes that would tip the object over: a quasi-static check made before a push is chosen.

A push presses the pusher (a vertical cylinder from `PUSHER_LOWER_END` above the table up) on the
object's side along a line from that height to the object's top. The horizontal force F at
height h_c is balanced by the table's friction at z = 0, so it moves the centre of pressure of
the table's support from below the centre of mass by F h_c / (m g) along the force; while the
object slides, F <= mu m g. The object tips over its leading bottom edge when that point leaves
the footprint: when mu h_c exceeds the horizontal distance from the (estimated) centre of mass
to the footprint's boundary along the push (the lever). A push is safe when

    lever >= mu * h_c + margin

for every force direction the push may take: the push's own, turned up to `spread_deg` either
way (the pusher's friction cone, atan 0.25 = 14 deg in the simulator, and the object's turn
during the push). Where along the contact line the force goes is statically indeterminate for
rigid bodies; h_c = PUSHER_LOWER_END + CONTACT_SHARE (height - PUSHER_LOWER_END), with the share
at the top of what PyBullet measured (the force-weighted contact height, 0.1-0.45 of the height
before tipping: its contact points sit at the line's ends, the lower one carrying most, once the
pushed face starts to lean away). The pusher's friction on the rising face, which holds the
object down, is left out (conservative). The margin is a mask pixel (3 mm at the table): the
footprint is the mask's contour (the support polygon is its convex hull).

Objects that are steady (`steady`: every lever from the footprint's centroid is long enough)
are not checked: they tip only where the centre of mass lies near an edge, which the PCOM
estimate does not resolve (its errors: 1-2 cm, 5 cm at worst).

Calibration (train, validation and tall shapes and flat-sided validation shapes, never the novel
library). Single random pushes with the true footprint and centre of mass tipped only where the
lever (along the push, +-15 deg) was below mu h_c with a share of 0.13-0.23. In the planner,
which knows the centre of mass only as its PCOM estimate, share 0.45, margin 3 mm and spread
20 deg leave no tip-over by a push on the tall shapes (100 trials; spread 15 deg: 3, share 0.25:
26; unchecked: 83 tipped or lost their outline), while checking the low shapes too cost
them 0.07 [0.02, 0.13] success (4 flat-sided validation shapes, 100 paired trials) and left 5 of
their 6 tip-overs.

What it cannot do: tell where in the footprint the centre of mass really is. On tall.yaml's
upright blocks (2.5-3 cm thick) a random PCOM may lie a few mm from a long side, and pushes the
check finds safe at the estimate still tip them, while the pushes it refuses leave few that turn
the object (docs/RESULTS.md, "Precise placement and tip-overs": `tall-heights` against
`tall-no-heights`). `pcom_radius` asks the lever of every centre of mass within that distance of
the estimate (`pcom_disc`) instead: 1 cm leaves no tip-over by a push on the tall shapes and no
success either (`tall-cautious`), so the planner's default is the estimate alone.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PUSHER_LOWER_END = 0.005      # m: the pusher's lower end above the table during a push (the contract's)
CONTACT_SHARE = 0.45          # h_c: this share of the contact line above its lower end


@dataclass(frozen=True)
class TipModel:
    """What the check needs to know of the object and the table."""

    height: float                 # m; 0 = unknown: every push is safe
    friction: float = 0.5         # the table's friction coefficient against the object
    margin: float = 0.003         # m the lever must exceed mu * h_c by
    spread_deg: float = 20.0      # the force's direction: the push's turned up to this either way
    pcom_radius: float = 0.0      # m: the lever must be long enough from every point this close to
                                  # the estimate (inside the footprint), not from the estimate alone

    @property
    def known(self) -> bool:
        return self.height > 0

    @property
    def contact_height(self) -> float:
        """h_c (m): the resultant's height on the contact line."""
        return PUSHER_LOWER_END + CONTACT_SHARE * (max(self.height, PUSHER_LOWER_END) - PUSHER_LOWER_END)

    @property
    def required_lever(self) -> float:
        """The smallest lever (m) of a safe push."""
        return self.friction * self.contact_height + self.margin


def levers(contour: np.ndarray, com, directions: np.ndarray) -> np.ndarray:
    """(N,) the distance (m) from com along each of directions (N, 2) to the boundary of the
    contour's convex hull (0 where com lies outside it)."""
    hull = _convex_hull(np.asarray(contour, float))
    com = np.asarray(com, float)
    d = np.asarray(directions, float)
    d = d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
    a, b = hull, np.roll(hull, -1, axis=0)
    edge = b - a
    normal = np.column_stack([edge[:, 1], -edge[:, 0]])           # outward for a CCW hull
    gap = ((a - com) * normal).sum(1)                              # > 0 while com is inside
    if np.any(gap < 0):
        return np.zeros(len(d))
    rate = d @ normal.T                                            # (N, E) approach to each edge
    with np.errstate(divide='ignore', invalid='ignore'):
        t = np.where(rate > 1e-12, gap[None] / rate, np.inf)
    return t.min(axis=1)


def safe_pushes(contour: np.ndarray, com, starts: np.ndarray, ends: np.ndarray, model: TipModel,
                fallback=None, camera=None) -> np.ndarray:
    """(N,) bool: which pushes (starts, ends: (N, 2)) do not tip the object over (all, when the
    height is unknown or the object is steady: `steady`). com: the centre of mass estimate; one
    outside the contour's hull is wrong, and `fallback` (the VCOM) is taken instead where given.
    camera: (position (3,), plane height) of the camera the contour was seen by: the footprint is
    then bounded as `footprint_views` says."""
    starts, ends = np.atleast_2d(np.asarray(starts, float)), np.atleast_2d(np.asarray(ends, float))
    if not model.known or len(starts) == 0 or steady(contour, model, fallback, camera):
        return np.ones(len(starts), bool)
    d = ends - starts
    directions = np.concatenate([_turned(d, a) for a in (-model.spread_deg, 0.0, model.spread_deg)])
    centre = com
    lever = _levers_seen(contour, centre, directions, model, camera)
    if fallback is not None and not np.any(lever > 0):
        centre = fallback
        lever = _levers_seen(contour, centre, directions, model, camera)
    for point in pcom_disc(contour, centre, model.pcom_radius):
        lever = np.minimum(lever, _levers_seen(contour, point, directions, model, camera))
    return lever.reshape(3, len(d)).min(axis=0) >= model.required_lever


DISC_DIRECTIONS = 12          # points on the circle of pcom_disc


def pcom_disc(contour: np.ndarray, centre, radius: float) -> np.ndarray:
    """(K, 2) points on the circle of `radius` about centre, each pulled in to just inside the
    contour's hull where the circle leaves it (none for radius 0 or a centre outside the hull)."""
    if radius <= 0:
        return np.empty((0, 2))
    angles = np.radians(np.arange(DISC_DIRECTIONS) * 360.0 / DISC_DIRECTIONS)
    u = np.column_stack([np.cos(angles), np.sin(angles)])
    reach = levers(contour, centre, u)
    return np.asarray(centre, float) + np.minimum(radius, 0.999 * reach)[:, None] * u


def steady(contour: np.ndarray, model: TipModel, centroid=None, camera=None) -> bool:
    """Whether no push tips the object with its centre of mass at the footprint's centroid (the
    VCOM; the contour's mean where none is given): every lever from it is long enough. Such an
    object tips only where its centre of mass lies near an edge, which the PCOM estimate (errors
    of 1-2 cm) cannot tell: on the validation shapes checking them anyway cost 0.07 success and
    prevented no tip-over (module docstring), so they are not checked."""
    centre = np.mean(np.asarray(contour, float), axis=0) if centroid is None else centroid
    return bool(_levers_seen(contour, centre, ALL_DIRECTIONS, model, camera).min() >= model.required_lever)


ALL_DIRECTIONS = np.column_stack([np.cos(np.radians(np.arange(0, 360, 5))),
                                  np.sin(np.radians(np.arange(0, 360, 5)))])


def _levers_seen(contour, point, directions, model: TipModel, camera) -> np.ndarray:
    """levers() from point, on the footprint as the camera bounds it (the contour itself without one)."""
    if camera is None:
        return levers(contour, point, directions)
    views, ground = footprint_views(contour, point, model.height, *camera)
    return np.min([levers(v, ground, directions) for v in views], axis=0)


def _turned(v: np.ndarray, deg: float) -> np.ndarray:
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    return np.column_stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1]])


def footprint_views(contour: np.ndarray, com, height: float, camera_position, plane_height: float):
    """([two outlines whose intersection bounds the footprint], the centre of mass on the table)
    for a prism `height` tall whose silhouette `contour` a camera at camera_position (table frame)
    saw, its rays met with the plane z = plane_height. The silhouette spans the projections of
    the bottom and the top face: scaled about the point below the camera by H / (H - z_p) it
    holds the footprint's bottom, by (H - height) / (H - z_p) its top face moved onto the
    bottom's place; the centre of mass, seen about half-way up, by (H - height / 2) / (H - z_p)."""
    c = np.asarray(camera_position, float)
    foot, up = c[:2], float(c[2])
    seen = up - float(plane_height)
    contour = np.asarray(contour, float)

    def scaled(points, factor):
        return foot + (np.asarray(points, float) - foot) * factor

    return ([scaled(contour, up / seen), scaled(contour, (up - height) / seen)],
            scaled(com, (up - height / 2) / seen))


def _cross(u: np.ndarray, v: np.ndarray) -> float:
    return float(u[0] * v[1] - u[1] * v[0])


def _convex_hull(points: np.ndarray) -> np.ndarray:
    """The convex hull (CCW, no repeated point) of (N, 2) points (monotone chain)."""
    pts = np.unique(points, axis=0)
    if len(pts) < 3:
        return pts

    def half(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and _cross(out[-1] - out[-2], p - out[-2]) <= 0:
                out.pop()
            out.append(p)
        return out[:-1]

    return np.array(half(pts) + half(pts[::-1]))


MAX_HEIGHT = 0.5              # m: a measured height above this is not an object on the table


def height_problem(height) -> str:
    """Why a measured object height (m) cannot be used ('' if it can)."""
    try:
        h = float(height)
    except (TypeError, ValueError):
        return f'{height!r} is not a number'
    if not (0.0 <= h <= MAX_HEIGHT):
        return f'{h} m is not in [0, {MAX_HEIGHT}] m'
    return ''
