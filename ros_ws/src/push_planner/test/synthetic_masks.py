"""Synthetic masks for the planning tests: the simulator's camera model and filled polygons."""
import math

import cv2
import numpy as np

from push_perception.geometry import CameraModel

K = np.array([[500.0, 0, 127.5], [0, 500.0, 127.5], [0, 0, 1]])


def top_camera() -> CameraModel:
    """The simulator's camera: 256 x 256 px, f = 500 px, 1.5 m above the table, looking down."""
    return CameraModel(K, 256, 256, (0.0, 0.0, 1.5), (1.0, 0.0, 0.0, 0.0))


def place(poly, x, y, yaw):
    """The (N,2) polygon turned by yaw about its origin, then moved to (x, y)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return poly @ np.array([[c, s], [-s, c]]) + (x, y)


def polygon_mask(camera, poly):
    """The 0/255 mask of a filled table polygon (sub-pixel edges)."""
    mask = np.zeros((camera.height, camera.width), np.uint8)
    cv2.fillPoly(mask, [np.round(camera.table_to_pixels(poly) * 16).astype(np.int32)], 255, cv2.LINE_8, shift=4)
    return mask


def prism_mask(camera, poly, height):
    """The 0/255 mask of a convex prism `height` tall standing on the table: the hull of its bottom
    and top faces as the camera sees them (the top face stretched away from below the camera)."""
    centre = np.asarray(camera.position, float)

    def seen_at(z):   # where the rays to the points at height z meet the camera model's plane
        scale = (centre[2] - camera.plane_height) / (centre[2] - z)
        return centre[:2] + (np.asarray(poly, float) - centre[:2]) * scale

    hull = cv2.convexHull(np.concatenate([seen_at(0.0), seen_at(height)]).astype(np.float32))[:, 0]
    return polygon_mask(camera, hull.astype(float))
