"""Pictures of one pushing episode (ROS-free): an animated GIF of the masks and a summary plot.

A `DemoStep` is what an observer of the topics saw around one executed push: the mask before it,
the push, the planner's status, the PCOM estimate and truth, and the sim's RGB view during the
push; an `EpisodeTrace` builds them from the messages in order (the live demo and render_bag).
"""
from __future__ import annotations

import io
import math
from dataclasses import dataclass, field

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
    scene: np.ndarray | None = None   # the last RGB view (/sim/scene_image) up to the push's result


def _nan2() -> np.ndarray:
    return np.full(2, np.nan)


@dataclass
class EpisodeTrace:
    """What the topics said during an episode, fed one message at a time: a DemoStep per push."""

    steps: list = field(default_factory=list)
    mask: np.ndarray | None = None          # the last mask
    status: object = None                   # the last PlannerStatus
    pcom: np.ndarray = field(default_factory=_nan2)
    truth: np.ndarray = field(default_factory=_nan2)
    scene: np.ndarray | None = None         # the last RGB view
    pushing: bool = False                   # a command is out and its result not back

    def on_command(self, start, end) -> None:
        if self.mask is None:
            return
        s = self.status
        self.steps.append(DemoStep(
            self.mask.copy(), np.asarray(start, float), np.asarray(end, float),
            s.stage if s else 0, s.position_error if s else math.nan,
            s.orientation_error if s else math.nan, self.pcom.copy(), self.truth.copy(), self.scene))
        self.pushing = True

    def on_result(self) -> None:
        self.pushing = False

    def on_scene(self, rgb: np.ndarray) -> None:
        self.scene = rgb
        if self.pushing and self.steps:
            self.steps[-1].scene = rgb          # the arm during the push, not before it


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


def _frame(fig, axes, step: DemoStep | None, mask, goal_mask, camera, title: str, view,
           scene=None):
    ax = axes[0]
    if len(axes) > 1:
        axes[1].clear()
        axes[1].set_axis_off()
        if scene is not None:
            axes[1].imshow(scene)
            axes[1].set_title('scene (/sim/scene_image)', fontsize=9)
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
              seconds_per_frame: float = 0.6, final_scene: np.ndarray | None = None) -> int:
    """One frame per push (mask before it, the push arrow, PCOMs; the RGB view of the push beside
    it when there is one) and a last frame; returns the number of frames."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    stage_name = {1: 'stage 1 (translate)', 2: 'stage 2 (orient)'}
    with_scene = final_scene is not None or any(s.scene is not None for s in steps)
    fig, axes = plt.subplots(1, 2 if with_scene else 1, figsize=(9.5 if with_scene else 4.5, 4.5),
                             squeeze=False)
    axes = axes[0]
    view = _view([s.mask for s in steps] + [final_mask, goal_mask])
    frames = [_frame(fig, axes, s, s.mask, goal_mask, camera,
                     f'push {k + 1}: {stage_name.get(s.stage, s.stage)}  '
                     f'err {s.position_error * 100:.1f} cm, {np.degrees(s.orientation_error):.0f} deg', view,
                     s.scene)
              for k, s in enumerate(steps)]
    frames.append(_frame(fig, axes, None, final_mask, goal_mask, camera, 'final', view, final_scene))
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
