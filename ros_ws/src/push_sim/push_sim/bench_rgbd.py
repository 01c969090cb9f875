"""Benchmark of the RGB-D camera (rgbd_camera): ms per frame (render, and render + depth noise) in
the fast and the arm world with the board shown and hidden, against one full-image TinyRenderer
pass over a visible table (the naive way); the largest pixel offset between the pinhole projection
and the render, with camera.py's OpenGL projection (before) and rgbd_camera's (after); the depth
noise sigma on the table; and the ChArUco corners detected at camera seeds 0-4 (with the object at
the sim's start pose, on the board).

Prints JSON lines {"name", "value", "unit"} like every benchmark of `make bench`.
"""
import json
import time

import cv2
import numpy as np
import pybullet as pb

from push_sim import objects
from push_sim.charuco_board import CharucoBoardBody
from push_sim.rgbd_camera import NEAR, FAR, TABLE_RGB, RgbdCamera, tiny_projection_matrix
from push_sim.world import PushWorld

FRAMES = 20
SEEDS = range(5)


def _ms(call, n: int = FRAMES) -> float:
    t0 = time.perf_counter()
    for _ in range(n):
        call()
    return 1e3 * (time.perf_counter() - t0) / n


def _frame_times(results: list) -> None:
    spec = objects.load_objects(objects.library_path('novel'))[0]
    camera = RgbdCamera(2)
    for mode in ('fast', 'arm'):
        world = PushWorld(mode)
        world.reset(spec)
        board = CharucoBoardBody()
        board.add(world.client)
        for shown in (True, False):
            board.show(shown)
            name = f"rgbd_frame_{mode}_board_{'shown' if shown else 'hidden'}"
            results.append((f'{name}_ms', _ms(lambda: camera.render(world.client, world.body,
                                                                     board)), 'ms'))
            results.append((f'{name}_with_noise_ms', _ms(lambda: camera.depth_mm(
                camera.render(world.client, world.body, board).depth)), 'ms'))
        board.show(False)
        pb.changeVisualShape(world.table, -1, rgbaColor=(*np.divide(TABLE_RGB, 255), 1.0),
                             physicsClientId=world.client)
        view, projection = camera.camera.view_matrix(), tiny_projection_matrix(camera.K, 640, 480)
        results.append((f'rgbd_full_tinyrenderer_{mode}_ms', _ms(lambda: pb.getCameraImage(
            640, 480, view, projection, shadow=0, renderer=pb.ER_TINY_RENDERER,
            physicsClientId=world.client), 5), 'ms'))
        world.close()
        board.close()


def _projection_offsets(results: list) -> None:
    """Centroids of flat 10 cm squares in the segmentation buffer vs their projection."""
    client = pb.connect(pb.DIRECT)
    half, yaw = 0.05, 0.3
    c, s = np.cos(yaw), np.sin(yaw)
    square = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * half @ np.array([[c, s], [-s, c]])
    vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=(half, half, 5e-5), physicsClientId=client)
    grid = [(x, y) for x in (-0.45, -0.22, 0.0, 0.22, 0.45) for y in (-0.33, 0.0, 0.33)]
    bodies = {pb.createMultiBody(0.0, -1, vis, (x, y, 0.002), pb.getQuaternionFromEuler((0, 0, yaw)),
                                 physicsClientId=client): (x, y) for x, y in grid}
    for name in ('before', 'after'):
        worst = 0.0
        for seed in (-1, *SEEDS):
            camera = RgbdCamera(seed).camera
            projection = (camera.projection_matrix(NEAR, FAR) if name == 'before'
                          else tiny_projection_matrix(camera.K, 640, 480))
            seg = np.asarray(pb.getCameraImage(640, 480, camera.view_matrix(), projection,
                                               renderer=pb.ER_TINY_RENDERER,
                                               physicsClientId=client)[4]).reshape(480, 640)
            for body, xy in bodies.items():
                v, u = np.nonzero(seg == body)
                x, y = camera.project(np.c_[square + xy, np.full(4, 0.002)]).T
                cross = x * np.roll(y, -1) - np.roll(x, -1) * y
                centre = np.array([((x + np.roll(x, -1)) * cross).sum(),
                                   ((y + np.roll(y, -1)) * cross).sum()]) / (3 * cross.sum())
                worst = max(worst, float(np.hypot(u.mean() - centre[0], v.mean() - centre[1])))
        results.append((f'rgbd_projection_max_offset_{name}_fix_px', worst, 'px'))
    pb.disconnect(client)


def _noise_and_corners(results: list) -> None:
    world = PushWorld('fast')
    world.reset(objects.load_objects(objects.library_path('novel'))[0])
    board = CharucoBoardBody()
    board.add(world.client)
    detector = cv2.aruco.CharucoDetector(board.board)
    for seed in SEEDS:
        camera = RgbdCamera(seed, noise_seed=seed)
        frame = camera.render(world.client, world.body, board)
        grey = cv2.cvtColor(frame.colour, cv2.COLOR_RGB2GRAY)
        corners, ids, _, _ = detector.detectBoard(grey)
        found = 0 if ids is None else len(ids)
        results.append((f'rgbd_board_corners_seed_{seed}', found, f'of {len(board.corners_in_table())}'))
        if found:
            error = np.linalg.norm(corners.reshape(-1, 2)
                                   - camera.project(board.corners_in_table())[ids.ravel()], axis=1)
            results.append((f'rgbd_board_corner_error_seed_{seed}_mean_px', float(error.mean()), 'px'))
        if seed == 0:
            board.show(False)
            bare = camera.render(world.client, world.body, board)
            depth, table = bare.depth, bare.segmentation < 0
            reading = camera.depth_mm(depth)
            valid = table & (reading > 0)
            error = reading[valid] / 1000.0 - depth[valid]
            results.append(('rgbd_depth_sigma_table_mm', 1e3 * float(error.std()), 'mm'))
            results.append(('rgbd_depth_missing_table_fraction', float(1 - valid.sum() / table.sum()),
                            ''))
            board.show(True)
    world.close()
    board.close()


def main() -> None:
    results: list = []
    _frame_times(results)
    _projection_offsets(results)
    _noise_and_corners(results)
    for name, value, unit in results:
        print(json.dumps({'name': name, 'value': round(value, 4), 'unit': unit}), flush=True)


if __name__ == '__main__':
    main()
