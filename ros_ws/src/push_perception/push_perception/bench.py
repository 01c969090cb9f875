"""Timing of the geometry library on synthetic masks; prints JSON lines {"name", "value", "unit"}."""
import json
import time

import cv2
import numpy as np

from push_perception.geometry import CameraModel, first_contacts, mask_state, relative_pose, transform_mask

K = [[500.0, 0.0, 127.5], [0.0, 500.0, 127.5], [0.0, 0.0, 1.0]]
L_SHAPE = np.array([[0.0, 0.0], [0.08, 0.0], [0.08, 0.03], [0.03, 0.03], [0.03, 0.07], [0.0, 0.07]])


def _timed(fn, repeats: int) -> float:
    fn()
    t0 = time.perf_counter()
    for _ in range(repeats):
        fn()
    return (time.perf_counter() - t0) / repeats * 1e3


def _emit(name: str, value: float, unit: str) -> None:
    print(json.dumps({'name': name, 'value': round(value, 4), 'unit': unit}), flush=True)


def main(args=None) -> None:
    cam = CameraModel(K, 256, 256, (0.0, 0.0, 1.5), (1.0, 0.0, 0.0, 0.0))
    mask = np.zeros((256, 256), np.uint8)
    uv = cam.table_to_pixels(L_SHAPE - L_SHAPE.mean(axis=0))
    cv2.fillPoly(mask, [np.rint(uv).astype(np.int32)], 255)
    state = mask_state(mask, cam)
    rng = np.random.default_rng(0)
    ang = rng.uniform(-np.pi, np.pi, 500)
    starts = state.vcom + 0.15 * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    ends = state.vcom + rng.uniform(-0.03, 0.03, (500, 2))
    moved = transform_mask(mask, cam, 0.03, -0.02, np.deg2rad(37.0))
    _emit('mask_state_per_mask', _timed(lambda: mask_state(mask, cam), 50), 'ms')
    _emit('contour_points', float(len(state.contour)), 'count')
    _emit('first_contacts_500', _timed(lambda: first_contacts(state.contour, state.normals, starts, ends), 50), 'ms')
    _emit('relative_pose', _timed(lambda: relative_pose(mask, moved, cam), 20), 'ms')
    _emit('transform_mask', _timed(lambda: transform_mask(mask, cam, 0.03, -0.02, 0.6), 50), 'ms')


if __name__ == '__main__':
    main()
