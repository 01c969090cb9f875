"""A picture of what the view showed, drawn from its saved file (no Foxglove app needed): the
table scene at the end (top down, `table` frame), the last mask, and the error series.

    python scripts/view_picture.py view.mcap docs/view.png
"""
from __future__ import annotations

import math

import numpy as np

from push_planner.view import model
from push_planner.view.readback import final_scene, read_view


def _rgba(c) -> tuple:
    return (c['r'], c['g'], c['b'], c['a']) if c else (0, 0, 0, 1)


def _yaw(q) -> float:
    return 2 * math.atan2(q['z'], q['w']) if q else 0.0


def draw_entity(ax, e: dict) -> None:
    """The primitives of one SceneEntity (dict), projected on the table plane."""
    from matplotlib.patches import Ellipse
    for line in e['lines']:
        pts = np.array([[p['x'], p['y']] for p in line['points']]).reshape(-1, 2)
        if line['type'] == 1 and len(pts):                      # LineLoop
            pts = np.vstack([pts, pts[:1]])
        if line['type'] == 2:                                   # LineList
            for a, b in zip(pts[::2], pts[1::2]):
                ax.plot([a[0], b[0]], [a[1], b[1]], color=_rgba(line['color']), lw=1)
        else:
            ax.plot(pts[:, 0], pts[:, 1], color=_rgba(line['color']), lw=1.5)
    for a in e['arrows']:
        p, yaw = a['pose']['position'], _yaw(a['pose']['orientation'])
        length = a['shaft_length'] + a['head_length']
        ax.arrow(p['x'], p['y'], length * math.cos(yaw), length * math.sin(yaw),
                 width=max(a['shaft_diameter'], 1e-4), head_width=a['head_diameter'],
                 head_length=a['head_length'], length_includes_head=True, color=_rgba(a['color']))
    for s in e['spheres']:
        p = s['pose']['position']
        ax.add_patch(Ellipse((p['x'], p['y']), s['size']['x'], s['size']['y'], color=_rgba(s['color'])))
    for c in e['cylinders']:
        p = c['pose']['position']
        ax.add_patch(Ellipse((p['x'], p['y']), c['size']['x'], c['size']['y'], color=_rgba(c['color'])))


def render(path, out, size=(9.6, 4.2), dpi=80) -> dict:
    """Draws the saved view into the PNG `out`; returns what it drew (entity ids, series length)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    messages = read_view(path)
    shown = final_scene(messages)
    errors = [m for m in messages if m.topic == model.ERRORS]
    masks = [m for m in messages if m.topic == model.MASK]
    planner = [m for m in messages if m.topic == model.PLANNER]
    fig = plt.figure(figsize=size, dpi=dpi)
    ax = fig.add_axes([0.08, 0.12, 0.4, 0.8])
    for e in shown.values():
        draw_entity(ax, e)
    ax.set_xlim(-0.35, 0.35)
    ax.set_ylim(-0.3, 0.3)
    ax.set_aspect('equal')
    ax.set_xlabel('x (m, table)')
    ax.set_ylabel('y (m)')
    title = planner[-1].data if planner else None
    ax.set_title(f"goal {title['goal_id']}: {title['stage']}, {title['outcome']}" if title else '/view/scene',
                 fontsize=9)
    if masks:
        m = masks[-1].data
        inset = fig.add_axes([0.52, 0.55, 0.18, 0.35])
        image = np.frombuffer(m['data'], np.uint8).reshape(m['height'], m['step'])[:, :m['width']]
        inset.imshow(image, cmap='gray')
        inset.set_title('/view/mask', fontsize=8)
        inset.axis('off')
    plot = fig.add_axes([0.76, 0.15, 0.21, 0.7])
    t0 = errors[0].log_time_ns if errors else 0
    t = [(m.log_time_ns - t0) / 1e9 for m in errors]
    plot.plot(t, [m.data['position_error_cm'] for m in errors], label='position (cm)')
    plot.plot(t, [m.data['orientation_error_deg'] for m in errors], label='orientation (deg)')
    plot.set_xlabel('s')
    plot.set_title('/view/errors', fontsize=8)
    plot.legend(fontsize=7)
    fig.savefig(out)
    plt.close(fig)
    return {'entities': sorted(shown), 'errors': len(errors), 'masks': len(masks)}
