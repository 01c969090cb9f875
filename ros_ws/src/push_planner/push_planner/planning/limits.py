"""Safety limits derived from the camera: push-start clearance and the part of the table in view.

Clearance: the driver refuses a start on the object or closer to it than the pusher radius plus 1 mm
(docs/INTERFACES.md); the mask's outline lies within MASK_ERROR_PX pixels of the true outline
(half a pixel of quantisation, the blur of the renderer or lens, and the parallax of the object's
top edge at the table-plane height of the camera model). So a start keeps
PUSHER_RADIUS + DRIVER_MARGIN + MASK_ERROR_PX * (the largest pixel footprint on the table), 12 mm
for the simulator's camera (3 mm pixels). View: goals whose footprint would leave the image are
refused, and the full planner drops pushes predicted to carry the object out of it.
"""
from __future__ import annotations

import numpy as np

from push_perception.contract import PUSHER_RADIUS
from push_perception.geometry import CameraModel

DRIVER_MARGIN = 0.001        # m beyond the pusher radius that the driver insists on
MASK_ERROR_PX = 2.0          # pixels between a mask's outline and the true one, at most


def pixel_footprint(camera: CameraModel) -> float:
    """The largest distance (m) on the table between neighbouring pixels, over the image's centre
    and corners."""
    w, h = camera.width - 1, camera.height - 1
    points = np.array([[w / 2, h / 2], [0, 0], [w - 1, 0], [0, h - 1], [w - 1, h - 1]], float)
    base = camera.pixels_to_table(points)
    steps = [camera.pixels_to_table(points + d) - base for d in ((1.0, 0.0), (0.0, 1.0))]
    return float(max(np.linalg.norm(s, axis=1).max() for s in steps))


def start_clearance(camera: CameraModel) -> float:
    """The distance (m) every push start keeps from the mask's contour."""
    return PUSHER_RADIUS + DRIVER_MARGIN + MASK_ERROR_PX * pixel_footprint(camera)


def view_box(camera: CameraModel, margin: float = 0.0) -> tuple[float, float, float, float]:
    """(xmin, xmax, ymin, ymax) of the largest table rectangle inside the image, shrunk by margin."""
    w, h = camera.width - 1, camera.height - 1
    c = camera.pixels_to_table(np.array([[0, 0], [w, 0], [0, h], [w, h]], float))
    xs, ys = np.sort(c[:, 0]), np.sort(c[:, 1])
    return (float(xs[1]) + margin, float(xs[2]) - margin, float(ys[1]) + margin, float(ys[2]) - margin)


def footprint_in_view(center, radius: float, box) -> bool:
    """Whether a disc of `radius` about `center` lies inside box = (xmin, xmax, ymin, ymax)."""
    x, y = float(center[0]), float(center[1])
    return box[0] <= x - radius and x + radius <= box[1] and box[2] <= y - radius and y + radius <= box[3]
