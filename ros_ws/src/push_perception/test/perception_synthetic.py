"""Synthetic masks of known geometry, drawn through the ARCHITECTURE.md camera."""
import numpy as np
from matplotlib.path import Path

from push_perception.geometry import CameraModel

K = [[500.0, 0.0, 127.5], [0.0, 500.0, 127.5], [0.0, 0.0, 1.0]]


def camera(plane_height=0.02):
    return CameraModel(K, 256, 256, (0.0, 0.0, 1.5), (1.0, 0.0, 0.0, 0.0), plane_height)


def place(vertices, x, y, yaw):
    """Polygon vertices (object frame) moved to pose (x, y, yaw) in `table`."""
    v = np.asarray(vertices, dtype=float)
    c, s = np.cos(yaw), np.sin(yaw)
    return v @ np.array([[c, s], [-s, c]]) + [x, y]


def centroid(poly):
    """Area centroid of a simple polygon."""
    x, y = poly[:, 0], poly[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    cross = x * y1 - x1 * y
    a = cross.sum() / 2
    return np.array([((x + x1) * cross).sum(), ((y + y1) * cross).sum()]) / (6 * a)


def polygon_mask(cam, poly, size=256):
    """0/255 mask of the pixels whose centre lies inside a table polygon."""
    v, u = np.mgrid[0:size, 0:size]
    inside = Path(cam.table_to_pixels(poly)).contains_points(np.stack([u.ravel(), v.ravel()], axis=1))
    return np.where(inside, 255, 0).astype(np.uint8).reshape(size, size)


def disk_mask(cam, center, radius, size=256):
    """0/255 mask of the pixels whose centre lies inside a table disk."""
    v, u = np.mgrid[0:size, 0:size]
    xy = cam.pixels_to_table(np.stack([u.ravel(), v.ravel()], axis=1))
    inside = np.linalg.norm(xy - center, axis=1) <= radius
    return np.where(inside, 255, 0).astype(np.uint8).reshape(size, size)


RECT = [[-0.04, -0.02], [0.04, -0.02], [0.04, 0.02], [-0.04, 0.02]]
SQUARE = [[-0.03, -0.03], [0.03, -0.03], [0.03, 0.03], [-0.03, 0.03]]
TRIANGLE = [[0.0, 0.0], [0.09, 0.0], [0.02, 0.05]]
L_SHAPE = [[0.0, 0.0], [0.08, 0.0], [0.08, 0.03], [0.03, 0.03], [0.03, 0.07], [0.0, 0.07]]
