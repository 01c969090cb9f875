"""Pictures of one pushing episode (ROS-free): an animated GIF of the masks and a summary plot.

A `DemoStep` is what an observer of the topics saw around one executed push: the mask before it,
the push, the planner's status and the PCOM estimate and truth after it.
"""
from __future__ import annotations

import io
from dataclasses import dataclass

import numpy as np


@dataclass
class DemoStep:
    mask: np.ndarray             # the mask before the push (0/255)
    start: np.ndarray            # push segment (m, table)
    end: np.ndarray
    stage: int                   # PlannerStatus stage of the push
    position_error: float        # planner's errors before the push (m, rad)
    orientation_error: float
    pcom_estimate: np.ndarray    # PPE's estimate before the push (m, table; NaN if none)
    pcom_true: np.ndarray        # simulator's truth before the push (NaN if unknown)


def _outline(mask: np.ndarray) -> np.ndarray:
    import cv2
    contours, _ = cv2.findContours((mask > 0).astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        return np.zeros((0, 2))
    pts = max(contours, key=len).reshape(-1, 2).astype(float)
    return np.vstack([pts, pts[:1]])


def _view(masks: list[np.ndarray], margin: int = 25) -> tuple[float, float, float, float]:
    """Pixel limits (u0, u1, v1, v0) of a square around every mask's foreground."""
    fg = np.any(np.stack([m > 0 for m in masks]), axis=0)
    v, u = np.nonzero(fg)
    if not len(u):
        h, w = masks[0].shape
        return 0, w, h, 0
    cu, cv = (u.min() + u.max()) / 2, (v.min() + v.max()) / 2
    half = max(u.max() - u.min(), v.max() - v.min()) / 2 + margin
    return cu - half, cu + half, cv + half, cv - half


def _frame(fig, ax, step: DemoStep | None, mask, goal_mask, camera, title: str, view):
    ax.clear()
    ax.imshow(mask, cmap='gray', vmin=0, vmax=255)
    ax.set_xlim(view[0], view[1])
    ax.set_ylim(view[2], view[3])
    g = _outline(goal_mask)
    if len(g):
        ax.plot(g[:, 0], g[:, 1], color='lime', lw=1.5, label='goal')
    if step is not None:
        (su, sv), (eu, ev) = camera.table_to_pixels(np.array([step.start, step.end]))
        ax.annotate('', xy=(eu, ev), xytext=(su, sv),
                    arrowprops=dict(arrowstyle='->', color='red', lw=2))
        for xy, style, label in ((step.pcom_estimate, 'co', 'PCOM (PPE)'),
                                 (step.pcom_true, 'y*', 'PCOM (true)')):
            if np.all(np.isfinite(xy)):
                u, v = camera.table_to_pixels(np.asarray(xy)[None])[0]
                ax.plot(u, v, style, ms=8, label=label)
    ax.set_title(title, fontsize=9)
    ax.set_axis_off()
    ax.legend(loc='lower left', fontsize=7)
    buf = io.BytesIO()
    fig.savefig(buf, format='png', dpi=80)
    buf.seek(0)
    from PIL import Image
    return Image.open(buf).convert('P', palette=Image.ADAPTIVE)


def write_gif(path, steps: list[DemoStep], final_mask: np.ndarray, goal_mask: np.ndarray, camera,
              seconds_per_frame: float = 0.6) -> int:
    """One frame per push (mask before it, the push arrow, PCOMs) and a last frame; returns frames."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    stage_name = {1: 'stage 1 (translate)', 2: 'stage 2 (orient)'}
    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    view = _view([s.mask for s in steps] + [final_mask, goal_mask])
    frames = [_frame(fig, ax, s, s.mask, goal_mask, camera,
                     f'push {k + 1}: {stage_name.get(s.stage, s.stage)}  '
                     f'err {s.position_error * 100:.1f} cm, {np.degrees(s.orientation_error):.0f} deg', view)
              for k, s in enumerate(steps)]
    frames.append(_frame(fig, ax, None, final_mask, goal_mask, camera, 'final', view))
    plt.close(fig)
    frames[0].save(path, save_all=True, append_images=frames[1:], loop=0,
                   duration=int(seconds_per_frame * 1000))
    return len(frames)


def write_plot(path, steps: list[DemoStep], final_errors: tuple[float, float]) -> None:
    """Errors per push (both stages) and the PCOM estimate's error against the truth."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    k = np.arange(len(steps) + 1)
    pos = [s.position_error for s in steps] + [final_errors[0]]
    rot = [np.degrees(s.orientation_error) for s in steps] + [np.degrees(final_errors[1])]
    pcom_err = [np.linalg.norm(s.pcom_estimate - s.pcom_true) * 1000 for s in steps]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    axes[0].plot(k, np.asarray(pos) * 100, 'o-')
    axes[0].axhline(5, color='g', ls='--', label='goal region')
    axes[0].set(xlabel='push', ylabel='position error (cm)')
    axes[1].plot(k, rot, 'o-')
    axes[1].axhline(10, color='g', ls='--', label='goal region')
    axes[1].set(xlabel='push', ylabel='orientation error (deg)')
    axes[2].plot(np.arange(len(steps)), pcom_err, 'o-')
    axes[2].set(xlabel='push', ylabel='|PCOM estimate - truth| (mm)')
    stage2 = [i for i, s in enumerate(steps) if s.stage == 2]
    for ax in axes:
        if stage2:
            ax.axvspan(stage2[0] - 0.5, len(steps) + 0.5, color='orange', alpha=0.1, label='stage 2')
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
