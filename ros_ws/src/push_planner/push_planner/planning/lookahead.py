"""The full planner's stage 2: a beam search over push sequences on the learned forward model.

Every node of the search is the object as the FDE predicts it: the contour, normals, VCOM and
PCOM moved rigidly by the predicted change (rotation about the VCOM, then the translation), so
new contacts for the next push come from the same geometry as on a real mask
(`project_candidates`). The root's candidates come from CAP toward the paper's sub-goal (or
uniformly, for the `random` variant); deeper ones uniformly around the rolled contour. Depth by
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
from push_planner.planning.orientation import symmetric_error
from push_planner.planning.stage2 import predict_changes, project_candidates, uniform_actions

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
    """A batch of predicted object states: each is its parent's geometry moved by `change`."""

    parents: list            # per node: (contour, normals, vcom) of the state the push was made in
    change: np.ndarray       # (N,3) predicted change of the push that led here
    vcom: np.ndarray         # (N,2)
    pcom: np.ndarray         # (N,2)
    error: np.ndarray        # (N,3): goal - vcom (m, m), remaining yaw turn (rad, modulo symmetry)
    root: np.ndarray         # (N,) index of the root candidate each descends from


@dataclass
class _Frontier:
    """Nodes chosen for expansion, with their contours rolled forward."""

    states: list             # MaskState per node (contour, normals, VCOM as predicted)
    pcom: np.ndarray
    error: np.ndarray
    root: np.ndarray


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


def roll(contour, normals, vcom, pcom, change) -> tuple:
    """Contour, normals, VCOM and PCOM after the rigid change (dx, dy, dyaw about the VCOM)."""
    c, s = math.cos(change[2]), math.sin(change[2])
    R = np.array([[c, -s], [s, c]])
    shift = np.asarray(vcom) + np.asarray(change[:2])
    return ((np.asarray(contour) - vcom) @ R.T + shift, np.asarray(normals) @ R.T, shift,
            (np.asarray(pcom) - vcom) @ R.T + shift)


def search(fde, state: MaskState, pcom, goal_xy, yaw_error: float, order: int,
           root_pushes: tuple, cfg: SearchConfig, view: tuple, rng: np.random.Generator,
           clearance: float, forward: float = PUSH_FORWARD,
           root_model=None) -> tuple[SearchResult, np.ndarray]:
    """Scores the root pushes (starts, ends, contacts, normals) by look-ahead; returns the result
    and the predicted change of every root push. root_model(starts, ends, contacts, normals, vcom,
    pcom, area) predicts the root pushes' changes (default: the FDE), deeper ones always use the FDE."""
    starts, ends, contacts, normals = root_pushes
    vcom, pcom = np.asarray(state.vcom, float), np.asarray(pcom, float)
    goal_xy = np.asarray(goal_xy, float)
    radius = float(np.linalg.norm(state.contour - vcom, axis=1).max())
    if root_model is None:
        predicted = predict_changes(fde, ends, contacts, normals, vcom, pcom, state.area)
    else:
        predicted = root_model(starts, ends, contacts, normals, vcom, pcom, state.area)
    nodes = _children((state.contour, state.normals, vcom), pcom, predicted, goal_xy,
                      np.full(len(predicted), yaw_error), order, np.arange(len(predicted)))
    keep = _in_view(nodes.vcom, radius, view) & np.all(np.isfinite(predicted), axis=1)
    evaluated = len(predicted)
    if not keep.any():
        return SearchResult(-1, math.inf, evaluated), predicted
    h = cost_to_go(nodes.error, cfg)
    root_h = np.where(keep, h, 0.0)
    best = np.full(len(predicted), math.inf)
    best[keep] = np.where(h[keep] == 0.0, 1.0, cfg.depth + h[keep])
    frontier = _select(nodes, keep & (h > 0.0), h, cfg.beam, state.area)
    for level in range(2, cfg.depth + 1):
        if frontier is None:
            break
        grown = []                       # (node index, ends, contacts, normals) per expanded node
        for i, st in enumerate(frontier.states):
            s, d = uniform_actions(st, cfg.branch, rng)
            s, e, c, n = project_candidates(st, s, d, forward, clearance=clearance)
            if len(s):
                grown.append((i, e, c, n))
        if not grown:
            break
        rows = np.concatenate([np.full(len(g[1]), g[0]) for g in grown])
        pred = predict_changes(fde, np.concatenate([g[1] for g in grown]),
                               np.concatenate([g[2] for g in grown]), np.concatenate([g[3] for g in grown]),
                               np.stack([st.vcom for st in frontier.states])[rows], frontier.pcom[rows],
                               state.area)
        evaluated += len(pred)
        nodes = _concat([_children((frontier.states[i].contour, frontier.states[i].normals,
                                    frontier.states[i].vcom), frontier.pcom[i], pred[rows == i],
                                   goal_xy, np.full(int((rows == i).sum()), frontier.error[i, 2]), order,
                                   np.full(int((rows == i).sum()), frontier.root[i]))
                         for i, *_ in grown])
        keep = _in_view(nodes.vcom, radius, view)
        h = cost_to_go(nodes.error, cfg)
        value = np.where(h == 0.0, float(level), cfg.depth + h)
        np.fmin.at(best, nodes.root[keep], value[keep])
        frontier = _select(nodes, keep & (h > 0.0), h, cfg.beam, state.area)
    ranking = np.argsort(best + TIE_BREAK * root_h, kind='stable')
    ranking = ranking[np.isfinite(best[ranking])]
    index = int(ranking[0]) if len(ranking) else -1
    return SearchResult(index, float(best[index]) if index >= 0 else math.inf, evaluated, ranking), predicted


def _children(parent: tuple, pcom, changes, goal_xy, yaw_errors, order, roots) -> _Nodes:
    """The nodes that the predicted changes make of one parent state (contour, normals, vcom)."""
    vcom = parent[2]
    c, s = np.cos(changes[:, 2]), np.sin(changes[:, 2])
    new_vcom = vcom + changes[:, :2]
    rel_p = np.asarray(pcom) - vcom
    new_pcom = np.stack([c * rel_p[0] - s * rel_p[1], s * rel_p[0] + c * rel_p[1]], 1) + new_vcom
    err = np.empty((len(changes), 3))
    err[:, :2] = goal_xy - new_vcom
    err[:, 2] = symmetric_error(yaw_errors - changes[:, 2], order)
    return _Nodes([parent] * len(changes), changes, new_vcom, new_pcom, err, np.asarray(roots))


def _concat(parts: list) -> _Nodes:
    return _Nodes(sum((p.parents for p in parts), []), np.concatenate([p.change for p in parts]),
                  np.concatenate([p.vcom for p in parts]), np.concatenate([p.pcom for p in parts]),
                  np.concatenate([p.error for p in parts]), np.concatenate([p.root for p in parts]))


def _select(nodes: _Nodes, ok: np.ndarray, h: np.ndarray, beam: int, area: float) -> _Frontier | None:
    """The `beam` nodes of lowest cost-to-go among `ok`, their contours rolled forward."""
    idx = np.flatnonzero(ok)
    if len(idx) == 0:
        return None
    idx = idx[np.argsort(h[idx], kind='stable')[:beam]]
    states = []
    for i in idx:
        contour, normals, vcom = nodes.parents[i]
        c, n, v, _ = roll(contour, normals, vcom, vcom, nodes.change[i])
        states.append(MaskState(True, '', 1, v, area=area, contour=c, normals=n))
    return _Frontier(states, nodes.pcom[idx], nodes.error[idx], nodes.root[idx])


def _in_view(vcom: np.ndarray, radius: float, view: tuple) -> np.ndarray:
    """(N,) whether an object of `radius` at each VCOM stays inside view = (xmin, xmax, ymin, ymax)."""
    xmin, xmax, ymin, ymax = view
    return ((vcom[:, 0] - radius >= xmin) & (vcom[:, 0] + radius <= xmax)
            & (vcom[:, 1] - radius >= ymin) & (vcom[:, 1] + radius <= ymax))
