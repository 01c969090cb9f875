"""The table calibration measured in the sim (docs/RESULTS.md): per camera seed, the D435-like
camera of `push_sim.rgbd_camera` (its perturbed pose, depth noise on) sees the default ChArUco
board of `push_sim.charuco_board` lying on the table in a plain PyBullet world;
`push_perception.charuco_calibration` calibrates from the colour image and FRAMES averaged depth
frames, as `calibrate` does. The calibration's `table` is the board's top, which the sim lifts
0.3 mm (`charuco_board.LIFT`) above its table top: that is in the errors, as a board's
thickness would be on a real table.

Reported against the true pose: the camera's orientation error (deg) and position error (mm),
and what the planner uses: table points of a grid over the workspace square |x|, |y| <= 0.2 m
(z = 0) projected to pixels through the TRUE camera and mapped back to z = 0 through the
CALIBRATED one land within 1 mm (median) and 2 mm (max) of where they are (the targets).

    python scripts/calibration_check.py [--seeds 0,1,2,3,4] [--frames 5] [--out out/calibration_check.json]
"""
from __future__ import annotations

import argparse
import json
import math
import pathlib

import numpy as np
import pybullet as pb

from push_perception.charuco_calibration import BoardSpec, average_depth, calibrate, workspace_errors
from push_sim.charuco_board import LIFT, CharucoBoardBody
from push_sim.rgbd_camera import RgbdCamera

TARGET_MEDIAN_MM, TARGET_MAX_MM = 1.0, 2.0


def pose_matrix(info: dict) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = np.asarray(pb.getMatrixFromQuaternion(info['quaternion'])).reshape(3, 3)
    T[:3, 3] = info['position']
    return T


def angle_deg(T: np.ndarray, T_true: np.ndarray) -> float:
    dR = T[:3, :3] @ T_true[:3, :3].T
    return math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(dR) - 1.0) / 2.0))))


def check_seed(client: int, board: CharucoBoardBody, seed: int, frames: int) -> dict:
    """Calibrate the camera of `seed` and compare with its true pose."""
    camera = RgbdCamera(camera_seed=seed, noise_seed=1000 + seed, noise=True)
    frame = camera.render(client, board=board)
    depth = average_depth([camera.depth_mm(frame.depth) for _ in range(frames)])
    result = calibrate(frame.colour, depth, camera.K)
    T_true, T = pose_matrix(camera.info()), result.T_table_camera
    ws = workspace_errors(camera.K, T_true, T) * 1000.0
    q = result.quality
    return {'seed': seed,
            'orientation_error_deg': angle_deg(T, T_true),
            'position_error_mm': float(np.linalg.norm(T[:3, 3] - T_true[:3, 3]) * 1000.0),
            'pnp_orientation_error_deg': angle_deg(result.T_table_camera_pnp, T_true),
            'pnp_position_error_mm': float(np.linalg.norm(result.T_table_camera_pnp[:3, 3]
                                                          - T_true[:3, 3]) * 1000.0),
            'position_error_xyz_mm': [float(v) for v in (T[:3, 3] - T_true[:3, 3]) * 1000.0],
            'workspace_median_mm': float(np.median(ws)), 'workspace_max_mm': float(np.max(ws)),
            'within_targets': bool(np.median(ws) <= TARGET_MEDIAN_MM and np.max(ws) <= TARGET_MAX_MM),
            'camera_height_m': float(T_true[2, 3]),
            **{k: q[k] for k in ('corners', 'reprojection_rms_px', 'plane_rms_m', 'position_std_mm',
                                 'rotation_std_deg', 'pnp_plane_angle_deg')}}


def markdown(rows: list[dict], frames: int) -> str:
    lines = [f'Table calibration in the sim (`scripts/calibration_check.py`, {frames} depth frames '
             f'averaged; workspace = |x|, |y| <= 0.2 m at z = 0, targets {TARGET_MEDIAN_MM:g} mm median, '
             f'{TARGET_MAX_MM:g} mm max; the board {LIFT * 1000:g} mm above the table top):', '',
             '| camera seed | height (m) | corners | reprojection RMS (px) | plane RMS (mm) | '
             'orientation error (deg) | position error (mm) | workspace median (mm) | workspace max (mm) '
             '| free PnP alone: orientation (deg) / position (mm) |',
             '|---|---|---|---|---|---|---|---|---|---|']
    for r in rows:
        lines.append(f"| {r['seed']} | {r['camera_height_m']:.3f} | {r['corners']} | "
                     f"{r['reprojection_rms_px']:.3f} | {r['plane_rms_m'] * 1000:.2f} | "
                     f"{r['orientation_error_deg']:.4f} | {r['position_error_mm']:.2f} | "
                     f"{r['workspace_median_mm']:.3f} | {r['workspace_max_mm']:.3f} | "
                     f"{r['pnp_orientation_error_deg']:.4f} / {r['pnp_position_error_mm']:.2f} |")
    return '\n'.join(lines) + '\n'


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seeds', default='0,1,2,3,4', help='camera seeds, comma-separated')
    parser.add_argument('--frames', type=int, default=5, help='depth frames averaged')
    parser.add_argument('--out', default='out/calibration_check.json')
    args = parser.parse_args()
    seeds = [int(s) for s in args.seeds.split(',') if s.strip()]
    board = BoardSpec()
    body = CharucoBoardBody(board.squares, board.square_length, board.marker_length, board.dictionary)
    client = pb.connect(pb.DIRECT)
    try:
        body.add(client)
        rows = [check_seed(client, body, seed, args.frames) for seed in seeds]
    finally:
        pb.disconnect(client)
        body.close()
    text = markdown(rows, args.frames)
    print(text)
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({'board': board.as_dict(), 'frames': args.frames,
                               'targets_mm': {'median': TARGET_MEDIAN_MM, 'max': TARGET_MAX_MM},
                               'seeds': rows,
                               'all_within_targets': all(r['within_targets'] for r in rows)},
                              indent=2) + '\n')
    print(f'wrote {out}')
    return 0 if all(r['within_targets'] for r in rows) else 1


if __name__ == '__main__':
    raise SystemExit(main())
