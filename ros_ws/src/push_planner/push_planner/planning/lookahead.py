"""The full planner's stage 2: a beam search over push sequences on the learned forward model.

Every node of the search is the object as the FDE predicts it: the contour, normals, VCOM and
PCOM moved rigidly by the predicted change (rotation about the VCOM, then the translation), so
new contacts for the next push come from the same geometry as on a real mask
(`stage2.reproject`). A node is kept as its pose relative to the root (turn and VCOM): one
depth's pushes, drawn for all its expanded nodes at once in the root's frame, are re-projected
onto the root's contour in one batch and then moved into each node's pose, which is the same as
re-projecting them onto each node's rolled contour (a rigid motion moves every contact with it)
at a fraction of the calls. The root's candidates come from CAP toward the paper's sub-goal (or
uniformly, for the `random` variant); deeper ones uniformly around the node's contour. Depth by
depth the `beam` best nodes by cost-to-go are expanded with `branch` pushes each; a sequence
is worth the number of pushes until it reaches the goal region (shrunk by `target_fraction`) or,
if it does not within `depth`, `depth` plus the cost-to-go of its last node. Sequences that reach
the region after the same number of pushes tie; the tie goes to the first push that leaves the
smaller cost-to-go itself (`TIE_BREAK`), not to the first candidate drawn, which may well be a
push that turns the object away. The first push of the best sequence is executed and the search
runs again on the next mask.

The cost-to-go counts pushes still needed for both errors together,
sqrt((dp / per_push_translation)^2 + (dyaw / per_push_rotation)^2) beyond the target region, so
no push that undoes the position while turning (or the reverse) looks good. Predicted VCOMs that
leave the camera's view (less the object's radius) are dropped.

Why a beam search: the FDE is a cheap batched MLP, so a few hundred candidates per level cost a
few milliseconds, and the best first push is found by enumerating, where CEM or MPPI would need
many more sequential iterations for the same depth and give a mean action that may not touch the
object at all (a push is discontinuous in where it starts).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from push_perception.geometry import PUSH_FORWARD, MaskState
from push_perception.transforms import rotate_vectors
from push_planner.planning.orientation import symmetric_error
from push_planner.planning.stage2 import in_workspace, predict_changes, reproject, uniform_actions

TIE_BREAK = 1e-3     # weight of a root push's own cost-to-go in its value: orders ties, nothing else


@dataclass(frozen=True)
class SearchConfig:
    depth: int = 3                       # pushes per sequence
    beam: int = 6                        # nodes expanded per depth
    branch: int = 48                     # uniform pushes per expanded node below the root
    per_push_translation: float = 0.015  # m: what one push is worth in the cost-to-go ...
    per_push_rotation_deg: float = 8.0   # ... deg
    target_position: float = 0.025       # m: the region a sequence aims for (inside the goal region)
    target_orientation_deg: float = 5.0


@dataclass
class _Nodes:
    """A batch of predicted object states, each the root's geometry turned by `yaw` about its
    VCOM and moved to `vcom`."""

    yaw: np.ndarray          # (N,) turn relative to the root's contour (rad)
    vcom: np.ndarray         # (N,2)
    pcom: np.ndarray         # (N,2)
    error: np.ndarray        # (N,3): goal - vcom (m, m), remaining yaw turn (rad, modulo symmetry)
    root: np.ndarray         # (N,) index of the root candidate each descends from

    def take(self, idx: np.ndarray) -> '_Nodes':
        return _Nodes(self.yaw[idx], self.vcom[idx], self.pcom[idx], self.error[idx], self.root[idx])


@dataclass(frozen=True)
class SearchResult:
    index: int               # root candidate chosen (-1: none)
    value: float             # its sequence value (pushes to the target region, or depth + cost-to-go)
    evaluated: int           # FDE predictions made
    ranking: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # roots by value, finite ones


def cost_to_go(error: np.ndarray, cfg: SearchConfig) -> np.ndarray:
    """(N,) pushes still needed for (N,3) errors, beyond the target region."""
    p = np.maximum(np.hypot(error[:, 0], error[:, 1]) - cfg.target_position, 0.0) / cfg.per_push_translation
    y = np.maximum(np.abs(error[:, 2]) - math.radians(cfg.target_orientation_deg), 0.0)
    return np.hypot(p, y / math.radians(cfg.per_push_rotation_deg))


def search(fde, state: MaskState, pcom, goal_xy, yaw_error: float, order: int,
           root_pushes: tuple, cfg: SearchConfig, view: tuple, rng: np.random.Generator,
           clearance: float, forward: float = PUSH_FORWARD, root_model=None) -> tuple[SearchResult, np.ndarray]:
    """Scores the root pushes (starts, ends, contacts, normals) by look-ahead; returns the result
    and the predicted change of every root push. root_model(starts, ends, contacts, normals, vcom,
    pcom, area) predicts the root pushes' changes (default: the FDE), deeper ones always use the FDE."""
    starts, ends, contacts, normals = root_pushes
    vcom = np.asarray(state.vcom, float)
    if root_model is None:
        predicted = predict_changes(fde, ends, contacts, normals, vcom, pcom, state.area)
    else:
        predicted = root_model(starts, ends, contacts, normals, vcom, np.asarray(pcom, float), state.area)
    return score_roots(fde, state, pcom, goal_xy, yaw_error, order, predicted, cfg, view, rng,
                       clearance, forward), predicted


def score_roots(fde, state: MaskState, pcom, goal_xy, yaw_error: float, order: int,
                predicted: np.ndarray, cfg: SearchConfig, view: tuple, rng, clearance: float,
                forward: float = PUSH_FORWARD) -> SearchResult:
    """One look-ahead over the roots whose first-push changes are `predicted` (NaN rows: dropped)."""
    vcom, pcom, goal_xy = (np.asarray(x, float) for x in (state.vcom, pcom, goal_xy))
    radius = float(np.linalg.norm(state.contour - vcom, axis=1).max())
    start = _Nodes(np.zeros(1), vcom[None], pcom[None], np.array([[*(goal_xy - vcom), yaw_error]]),
                   np.zeros(1, int))                    # the state the root pushes are made in
    nodes = _children(start, np.zeros(len(predicted), int), predicted, goal_xy, order)
    nodes.root = np.arange(len(predicted))              # each root push heads its own sequences
    keep = _in_view(nodes.vcom, radius, view) & np.all(np.isfinite(predicted), axis=1)
    evaluated = len(predicted)
    if not keep.any():
        return SearchResult(-1, math.inf, evaluated)
    h = cost_to_go(nodes.error, cfg)
    root_h = np.where(keep, h, 0.0)
    best = np.full(len(predicted), math.inf)
    best[keep] = np.where(h[keep] == 0.0, 1.0, cfg.depth + h[keep])
    frontier = _select(nodes, keep & (h > 0.0), h, cfg.beam)
    for level in range(2, cfg.depth + 1):
        if frontier is None:
            break
        rows, e, c, n = _expand(state, frontier, cfg.branch, rng, forward, clearance)
        if not len(rows):
            break
        pred = predict_changes(fde, e, c, n, frontier.vcom[rows], frontier.pcom[rows], state.area)
        evaluated += len(pred)
        nodes = _children(frontier, rows, pred, goal_xy, order)
        keep = _in_view(nodes.vcom, radius, view)
        h = cost_to_go(nodes.error, cfg)
        value = np.where(h == 0.0, float(level), cfg.depth + h)
        np.fmin.at(best, nodes.root[keep], value[keep])
        frontier = _select(nodes, keep & (h > 0.0), h, cfg.beam)
    ranking = np.argsort(best + TIE_BREAK * root_h, kind='stable')
    ranking = ranking[np.isfinite(best[ranking])]
    index = int(ranking[0]) if len(ranking) else -1
    return SearchResult(index, float(best[index]) if index >= 0 else math.inf, evaluated, ranking)


def _expand(state: MaskState, frontier: _Nodes, branch: int, rng, forward: float, clearance: float):
    """(parent row, ends, contacts, normals) of `branch` uniform pushes per frontier node that
    survive re-projection onto its contour, in world coordinates."""
    s, d = uniform_actions(state, branch * len(frontier.yaw), rng)
    s, e, c, n, kept = reproject(state, s, d, forward, clearance=clearance)
    rows = np.repeat(np.arange(len(frontier.yaw)), branch)
    yaw, vcom = frontier.yaw[rows], frontier.vcom[rows]
    s, e, c = (rotate_vectors(x - state.vcom, yaw) + vcom for x in (s, e, c))
    kept &= in_workspace(s, e)
    return rows[kept], e[kept], c[kept], rotate_vectors(n[kept], yaw[kept])


def _children(parents: _Nodes, rows: np.ndarray, changes: np.ndarray, goal_xy, order: int) -> _Nodes:
    """The nodes that the predicted changes make of the parents' rows (one change per row)."""
    vcom = parents.vcom[rows] + changes[:, :2]
    pcom = rotate_vectors(parents.pcom[rows] - parents.vcom[rows], changes[:, 2]) + vcom
    err = np.empty((len(changes), 3))
    err[:, :2] = goal_xy - vcom
    err[:, 2] = symmetric_error(parents.error[rows, 2] - changes[:, 2], order)
    return _Nodes(parents.yaw[rows] + changes[:, 2], vcom, pcom, err, parents.root[rows])


def _select(nodes: _Nodes, ok: np.ndarray, h: np.ndarray, beam: int) -> _Nodes | None:
    """The `beam` nodes of lowest cost-to-go among `ok`."""
    idx = np.flatnonzero(ok)
    if len(idx) == 0:
        return None
    return nodes.take(idx[np.argsort(h[idx], kind='stable')[:beam]])


def _in_view(vcom: np.ndarray, radius: float, view: tuple) -> np.ndarray:
    """(N,) whether an object of `radius` at each VCOM stays inside view = (xmin, xmax, ymin, ymax)."""
    xmin, xmax, ymin, ymax = view
    return ((vcom[:, 0] - radius >= xmin) & (vcom[:, 0] + radius <= xmax)
            & (vcom[:, 1] - radius >= ymin) & (vcom[:, 1] + radius <= ymax))
