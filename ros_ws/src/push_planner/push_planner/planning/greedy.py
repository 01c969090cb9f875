"""Stage 1: a greedy push that moves the VCOM toward the goal position without turning it.

The push runs along d = unit(goal - VCOM) on the line through the PCOM estimate, so the pushing
force points (nearly) through the centre of mass and the object translates. The pusher starts
`approach` before its first contact on that line and ends `forward` beyond it (the paper's
convention). If the line misses the contour or leaves the driver workspace, directions rotated by
small angles are tried, then the line through the VCOM.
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


def _aimed(state: MaskState, through: np.ndarray, d: np.ndarray, forward: float,
           approach: float, workspace: float, clearance: float):
    """(start, end) of the push along d on the line through `through`, or None."""
    radius = float(np.linalg.norm(state.contour - through, axis=1).max())
    far = through - d * (radius + approach)
    c = first_contacts(state.contour, state.normals, far[None], (far + 2 * (radius + approach) * d)[None])
    if not c.touch[0] or c.start_overlaps[0]:
        return None
    start = far + max(float(c.travel[0]) - approach, 0.0) * d
    end = push_end(start, d, state.contour, state.normals, forward)
    start = clear_starts(state.contour, start, d, clearance)[0]
    if not np.all(np.isfinite(np.concatenate([start, end]))) or np.any(np.abs(np.concatenate([start, end])) > workspace):
        return None
    return start, end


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
        push = _aimed(state, through, _rotate(d0, offset), forward, approach, workspace, clearance)
        if push is not None:
            return GreedyPush(push[0], push[1], through.copy(), offset, reason)
    return None


def greedy_variants(state: MaskState, goal_xy, pcom, lateral_offsets, forward: float = PUSH_FORWARD,
                    approach: float = 0.02, workspace: float = PUSH_WORKSPACE,
                    *, clearance: float) -> list[GreedyPush]:
    """Stage-1 pushes toward goal_xy on lines parallel to the one through pcom, shifted sideways by
    each offset (m); the full planner picks one by the FDE's prediction of what it does."""
    vcom, pcom = np.asarray(state.vcom, float), np.asarray(pcom, float)
    d = _unit(np.asarray(goal_xy, float) - vcom)
    side = np.array([-d[1], d[0]])
    out = []
    for offset in lateral_offsets:
        through = pcom + side * offset
        push = _aimed(state, through, d, forward, approach, workspace, clearance)
        if push is not None:
            out.append(GreedyPush(push[0], push[1], through, 0.0, f'line {offset * 1000:+.0f} mm beside the PCOM'))
    return out
