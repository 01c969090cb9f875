"""Stage 2: one CAP + FDE decision (seed paper, sec. I and Fig. 2).

Candidates (start, direction) come from CAP given the crops of the current and the sub-goal mask
(both centred at the current VCOM) and the PCOM, or, as a baseline, uniformly from the action
space the training data were drawn from. Each is re-projected to the paper's convention (the end
`forward` beyond the first contact); candidates that miss the object, start on or too close to it,
or leave the driver workspace are dropped. FDE predicts the change of each; the chosen push is
the one whose prediction is closest to the required change by `costs.change_cost`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from push_perception.contract import PUSH_WORKSPACE
from push_perception.dataset_schema import CROP_RESOLUTION, CROP_SIZE
from push_perception.geometry import (PUSH_FORWARD, CameraModel, MaskState, clear_starts,
                                      fde_features, first_contacts, table_crop)
from push_planner.planning.costs import change_cost

SOURCES = ('cap', 'uniform')
UNIFORM_CLEARANCE = 0.02        # uniform starts: this far outside the object's bounding circle
UNIFORM_LATERAL = 0.9           # ... offset across the object within +-0.9 of its half width
MIN_INCIDENCE = 0.5             # cos of the largest angle between a push and the contact normal


@dataclass(frozen=True)
class Stage2Choice:
    """The chosen push, its predicted change, and how many candidates there were."""

    start: np.ndarray | None           # None when no candidate survived
    end: np.ndarray | None
    predicted: np.ndarray | None       # FDE's (dx, dy, dyaw) for the chosen push
    cost: float
    sampled: int
    valid: int
    reason: str                        # '' or why nothing was chosen
    alternatives: np.ndarray | None = None   # (K, 4) the next-best pushes (start, end), best first


def uniform_actions(state: MaskState, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """(starts (n,2), directions (n,2)): random directions, each aimed across the object."""
    rel = state.contour - state.vcom
    radius = float(np.linalg.norm(rel, axis=1).max())
    theta = rng.uniform(-np.pi, np.pi, n)
    d = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    perp = np.stack([-d[:, 1], d[:, 0]], axis=1)
    half_width = np.abs(perp @ rel.T).max(axis=1)
    lateral = rng.uniform(-UNIFORM_LATERAL, UNIFORM_LATERAL, n) * half_width
    starts = state.vcom + perp * lateral[:, None] - d * (radius + UNIFORM_CLEARANCE)
    return starts, d


def cap_actions(cap, crop: np.ndarray, goal_crop: np.ndarray, vcom: np.ndarray, pcom: np.ndarray,
                n: int, generator: torch.Generator | None) -> tuple[np.ndarray, np.ndarray]:
    """(starts (n,2), directions (n,2), unnormalised) from CAP samples relative to the VCOM."""
    rel = cap.sample(crop, goal_crop, np.asarray(pcom, float) - vcom, n, generator)
    starts = vcom + rel[:, :2].astype(float)
    return starts, rel[:, 2:] - rel[:, :2]


def project_candidates(state: MaskState, starts: np.ndarray, directions: np.ndarray,
                       forward: float = PUSH_FORWARD, approach: float = 0.02,
                       workspace: float = PUSH_WORKSPACE, min_incidence: float = MIN_INCIDENCE,
                       *, clearance: float):
    """(starts, ends, contact points, contact normals) of the candidates that survive re-projection.

    Only a sample's line matters (the pusher moves freely until it touches): each sample becomes
    the convention's push along its line, starting `approach` before the first contact (seen from
    far behind, so a start sampled inside the object is moved out; then backed off to
    `clearance` from the contour) and ending `forward` beyond it. Dropped: lines that miss the
    object, pushes that leave the driver workspace, and grazing pushes whose direction meets the
    contact normal at cos < min_incidence: they barely move the object, and data generation kept
    only pushes that move it, so the FDE has not learnt them.
    """
    length = np.linalg.norm(directions, axis=1)
    ok = np.isfinite(length) & (length > 1e-6) & np.all(np.isfinite(starts), axis=1)
    starts, ends, points, normals, kept = reproject(state, starts[ok], directions[ok] / length[ok, None],
                                                    forward, approach, min_incidence, clearance=clearance)
    kept &= in_workspace(starts, ends, workspace)
    return starts[kept], ends[kept], points[kept], normals[kept]


def reproject(state: MaskState, starts: np.ndarray, d: np.ndarray, forward: float = PUSH_FORWARD,
              approach: float = 0.02, min_incidence: float = MIN_INCIDENCE, *, clearance: float):
    """(starts, ends, contact points, contact normals, kept) of samples with unit directions d, in
    the frame of `state`: project_candidates' re-projection, every row kept in place, `kept`
    False for the lines it drops except by the workspace (a rigid motion of the object and the
    samples moves every output with them, which the look-ahead relies on)."""
    reach = 2.0 * float(np.linalg.norm(state.contour - state.vcom, axis=1).max()) + approach
    far = starts + ((state.vcom - starts) * d).sum(1, keepdims=True) * d - reach * d
    c = first_contacts(state.contour, state.normals, far, far + 2 * reach * d)
    travel = np.where(c.touch, c.travel, np.nan)[:, None]
    starts, ends = far + (travel - approach) * d, far + (travel + forward) * d
    starts = clear_starts(state.contour, starts, d, clearance)
    incidence = -(d * c.normal).sum(1)             # NaN where the line misses: dropped by touch
    kept = c.touch & (incidence >= min_incidence) & np.all(np.isfinite(starts), axis=1)
    return starts, ends, c.point, c.normal, kept


def in_workspace(starts: np.ndarray, ends: np.ndarray, workspace: float = PUSH_WORKSPACE) -> np.ndarray:
    """(N,) whether each push starts and ends inside the driver's square workspace."""
    return np.all(np.abs(np.concatenate([starts, ends], axis=1)) <= workspace, axis=1)


def check_fde(fde):
    """`fde`, or ValueError if it reads more than the contact features (models/shape_fde: an FDE
    that also reads the outline, tried and not adopted, which the planner does not feed)."""
    extra = getattr(fde, 'shape_samples', 0)
    if extra:
        raise ValueError(f'the planner plans with an FDE of the contact features only; this one also '
                         f'reads {extra} outline samples')
    return fde


@torch.inference_mode()
def predict_changes(fde, ends, contacts, normals, vcom, pcom, area) -> np.ndarray:
    """(N,3) FDE predictions (dx, dy, dyaw) of the pushes."""
    return fde(torch.from_numpy(fde_features(ends, contacts, normals, vcom, pcom, area))).double().numpy()


def candidate_pushes(cap, camera: CameraModel, mask, state: MaskState, subgoal_mask, pcom, n: int,
                     source: str, forward: float, rng, generator, clearance: float):
    """(starts, ends, contacts, normals) of the n sampled candidates that survive re-projection."""
    vcom = np.asarray(state.vcom, float)
    if source == 'cap':
        crop = table_crop(mask, camera, vcom, CROP_SIZE, CROP_RESOLUTION) > 0
        goal_crop = table_crop(subgoal_mask, camera, vcom, CROP_SIZE, CROP_RESOLUTION) > 0
        starts, dirs = cap_actions(cap, crop, goal_crop, vcom, np.asarray(pcom, float), n, generator)
    else:
        starts, dirs = uniform_actions(state, n, rng if rng is not None else np.random.default_rng())
    return project_candidates(state, starts, dirs, forward, clearance=clearance)


def choose_push(cap, fde, camera: CameraModel, mask: np.ndarray, state: MaskState,
                subgoal_mask: np.ndarray, required, pcom, n: int = 500, source: str = 'cap',
                deg_per_cm: float = 10.0, forward: float = PUSH_FORWARD,
                rng: np.random.Generator | None = None,
                generator: torch.Generator | None = None,
                *, clearance: float) -> Stage2Choice:
    """One stage-2 decision toward the required change (dx, dy, dyaw) of the sub-goal."""
    if source not in SOURCES:
        raise ValueError(f'candidate source must be one of {SOURCES}, got {source!r}')
    vcom, pcom = np.asarray(state.vcom, float), np.asarray(pcom, float)
    starts, ends, contacts, normals = candidate_pushes(cap, camera, mask, state, subgoal_mask, pcom, n,
                                                       source, forward, rng, generator, clearance)
    if len(starts) == 0:
        return Stage2Choice(None, None, None, float('inf'), n, 0,
                            f'none of {n} {source} candidates touches the object inside the workspace')
    predicted = predict_changes(fde, ends, contacts, normals, vcom, pcom, state.area)
    cost = change_cost(predicted, required, deg_per_cm)
    order = np.argsort(cost, kind='stable')
    best, others = int(order[0]), order[1:6]
    return Stage2Choice(starts[best], ends[best], predicted[best], float(cost[best]), n, len(starts), '',
                        np.hstack([starts[others], ends[others]]))
