"""Stage 1: a greedy push that moves the VCOM toward the goal position without turning it.

The push runs along d = unit(goal - VCOM) on the line through the PCOM estimate, so the pushing
force points (nearly) through the centre of mass and the object translates. The pusher starts
`approach` before its first contact on that line and ends `forward` beyond it (the paper's
convention). If the line misses the contour or leaves the driver workspace, directions rotated by
small angles are tried, then the line through the VCOM (`greedy_push`, the paper's stage 1).
`greedy_variants` gives the full planner's candidates instead: lines beside the PCOM, on the goal
direction and on directions turned from it, among which it chooses by the FDE's prediction.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from push_perception.contract import PUSH_WORKSPACE
from push_perception.geometry import PUSH_FORWARD, MaskState, clear_starts, first_contacts, push_end

FALLBACK_OFFSETS_DEG = (5.0, -5.0, 10.0, -10.0, 15.0, -15.0, 20.0, -20.0, 30.0, -30.0)


@dataclass(frozen=True)
class GreedyPush:
    """A stage-1 push; `through` is the point its line was aimed through."""

    start: np.ndarray
    end: np.ndarray
    through: np.ndarray
    offset_deg: float          # rotation of the direction away from unit(goal - VCOM)
    reason: str                # '' or why the nominal line was not used


def _unit(v: np.ndarray) -> np.ndarray:
    return v / max(float(np.linalg.norm(v)), 1e-12)


def _rotate(v: np.ndarray, deg: float) -> np.ndarray:
    c, s = np.cos(np.deg2rad(deg)), np.sin(np.deg2rad(deg))
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def _aimed(state: MaskState, throughs: np.ndarray, d: np.ndarray, forward: float,
           approach: float, workspace: float, clearance: float) -> list:
    """Per point of throughs (N,2): (start, end) of the push along d ((2,) or one per point, (N,2))
    on the line through it, or None."""
    d = np.broadcast_to(d, throughs.shape)
    radius = np.linalg.norm(state.contour[None] - throughs[:, None], axis=2).max(axis=1)
    far = throughs - (radius + approach)[:, None] * d
    c = first_contacts(state.contour, state.normals, far, far + (2 * (radius + approach))[:, None] * d)
    start = far + np.maximum(np.where(c.touch, c.travel, 0.0) - approach, 0.0)[:, None] * d
    end = push_end(start, d, state.contour, state.normals, forward)
    start = clear_starts(state.contour, start, d, clearance)
    both = np.concatenate([start, end], axis=1)
    ok = (c.touch & ~c.start_overlaps & np.all(np.isfinite(both), axis=1)
          & np.all(np.abs(both) <= workspace, axis=1))
    return [(start[i], end[i]) if ok[i] else None for i in range(len(throughs))]


def greedy_push(state: MaskState, goal_xy, pcom, forward: float = PUSH_FORWARD,
                approach: float = 0.02, workspace: float = PUSH_WORKSPACE,
                *, clearance: float) -> GreedyPush | None:
    """The stage-1 push toward goal_xy through pcom (see the module docstring); None if none fits."""
    vcom = np.asarray(state.vcom, float)
    pcom = np.asarray(pcom, float)
    d0 = _unit(np.asarray(goal_xy, float) - vcom)
    tries = [(pcom, 0.0, '')]
    tries += [(pcom, a, f'the line through the PCOM misses the object or the workspace: turned '
                        f'{a:+.0f} deg') for a in FALLBACK_OFFSETS_DEG]
    tries += [(vcom, 0.0, 'no line through the PCOM fits: aimed through the VCOM')]
    for through, offset, reason in tries:
        push = _aimed(state, through[None], _rotate(d0, offset), forward, approach, workspace, clearance)[0]
        if push is not None:
            return GreedyPush(push[0], push[1], through.copy(), offset, reason)
    return None


def greedy_variants(state: MaskState, goal_xy, pcom, lateral_offsets, forward: float = PUSH_FORWARD,
                    approach: float = 0.02, workspace: float = PUSH_WORKSPACE,
                    *, clearance: float, turns_deg=(0.0,)) -> list[GreedyPush]:
    """Stage-1 pushes toward goal_xy, the direction turned by each of turns_deg, on lines parallel
    to the one through pcom, shifted sideways by each offset (m), turn by turn (those that miss the
    object or the workspace left out); the full planner picks one by the FDE's prediction of what
    it does."""
    vcom, pcom = np.asarray(state.vcom, float), np.asarray(pcom, float)
    toward = _unit(np.asarray(goal_xy, float) - vcom)
    combos = [(turn, offset) for turn in turns_deg for offset in lateral_offsets]
    d = np.array([_rotate(toward, turn) for turn, _ in combos]).reshape(-1, 2)
    side = np.column_stack([-d[:, 1], d[:, 0]])
    throughs = pcom + np.array([offset for _, offset in combos])[:, None] * side
    pushes = _aimed(state, throughs, d, forward, approach, workspace, clearance)
    return [GreedyPush(p[0], p[1], through, turn, f'line {offset * 1000:+.0f} mm beside the PCOM'
                       + (f', turned {turn:+.0f} deg' if turn else ''))
            for (turn, offset), through, p in zip(combos, throughs, pushes) if p is not None]
