"""rgbd_mask's masks against the sim's exact ones (docs/RESULTS.md), in-process: per camera seed the
D435-like camera of `push_sim.rgbd_camera` (its perturbed pose, depth and colour noise on) is calibrated from
the board as `calibrate` does, the board is hidden, and each object of the library is put at
TRIALS random poses in the object workspace (a fast-mode PushWorld, the object settled); the
segmenter that `rgbd_mask` runs (`push_perception.rgbd_segment`, with the calibrated pose and
table plane) gets two noisy frames of the still scene (its still-scene check needs two), and its
mask is scored by IoU against the exact mask of the object in the colour camera's pixels (what
/sim/mask publishes). Targets: IoU median >= 0.95, 5th percentile >= 0.90.

    python scripts/rgbd_mask_check.py [--objects novel] [--trials 25] [--seeds 0,1] [--out out/rgbd_mask_check.json]
"""
from __future__ import annotations

import argparse
import json
import math
import pathlib
import time

import numpy as np

from push_perception.charuco_calibration import BoardSpec, average_depth, calibrate
from push_perception.rgbd_segment import RgbdSegmenter, depth_to_metres
from push_sim.charuco_board import CharucoBoardBody
from push_sim.objects import library_path, load_objects
from push_sim.rgbd_camera import RgbdCamera
from push_sim.world import PushWorld

TARGET_MEDIAN, TARGET_P5 = 0.95, 0.90


def iou(a: np.ndarray, b: np.ndarray) -> float:
    a, b = a > 0, b > 0
    union = np.count_nonzero(a | b)
    return float(np.count_nonzero(a & b) / union) if union else 1.0


def calibrated_segmenter(world: PushWorld, camera: RgbdCamera) -> tuple[RgbdSegmenter, dict]:
    """A segmenter with the pose `calibrate` finds from the board on the world's table."""
    board = BoardSpec()
    body = CharucoBoardBody(board.squares, board.square_length, board.marker_length, board.dictionary)
    body.add(world.client)
    try:
        frame = camera.render(world.client, board=body)
        depth = average_depth([camera.depth_mm(frame.depth) for _ in range(5)])
        result = calibrate(frame.colour, depth, camera.K)
    finally:
        body.show(False)
    segmenter = RgbdSegmenter()
    info = camera.info()
    segmenter.set_camera(camera.K, info['width'], info['height'])
    segmenter.set_pose(result.T_table_camera, (result.plane.normal, result.plane.offset))
    return segmenter, result.quality


def run(objects: str, trials: int, seeds: list[int]) -> dict:
    specs = load_objects(library_path(objects))
    rows, reasons, timings = [], {}, []
    for seed in seeds:
        world = PushWorld('fast')
        camera = RgbdCamera(camera_seed=seed, noise_seed=2000 + seed, noise=True)
        world.reset(specs[0], (0.0, 0.0, 0.0))
        segmenter, quality = calibrated_segmenter(world, camera)
        rng = np.random.default_rng(seed)
        for spec in specs:
            for k in range(trials):
                x, y = rng.uniform(-0.2, 0.2, 2)
                world.reset(spec, (float(x), float(y), float(rng.uniform(-math.pi, math.pi))))
                segmenter.reset()
                frame = camera.render(world.client, world.body)
                for _ in range(2):       # the still-scene check needs two frames
                    depth = depth_to_metres(camera.depth_mm(frame.depth), '16UC1')
                    t0 = time.perf_counter()
                    out = segmenter.segment(camera.colour_reading(frame.colour), depth)
                    timings.append(time.perf_counter() - t0)
                score = iou(out.mask, frame.mask) if out.mask is not None else 0.0
                if out.mask is None:
                    reasons[out.reason] = reasons.get(out.reason, 0) + 1
                rows.append({'seed': seed, 'object': spec.name, 'trial': k, 'iou': score,
                             'height_m': out.height, 'true_height_m': spec.height,
                             'reason': out.reason})
        world.close()
    ious = np.array([r['iou'] for r in rows])
    per_object = {}
    for spec in specs:
        s = np.array([r['iou'] for r in rows if r['object'] == spec.name])
        h = np.array([r['height_m'] - r['true_height_m'] for r in rows
                      if r['object'] == spec.name and math.isfinite(r['height_m'])])
        per_object[spec.name] = {'n': int(s.size), 'median': float(np.median(s)),
                                 'p5': float(np.percentile(s, 5)), 'min': float(s.min()),
                                 'height_error_mm_median': float(np.median(h) * 1000) if h.size else None}
    return {'objects': objects, 'trials_per_object': trials, 'camera_seeds': seeds,
            'n': int(ious.size), 'median': float(np.median(ious)),
            'p5': float(np.percentile(ious, 5)), 'min': float(ious.min()),
            'refused': reasons, 'segment_ms_median': float(np.median(timings) * 1000),
            'targets': {'median': TARGET_MEDIAN, 'p5': TARGET_P5},
            'within_targets': bool(np.median(ious) >= TARGET_MEDIAN
                                   and np.percentile(ious, 5) >= TARGET_P5),
            'per_object': per_object, 'trials': rows}


def markdown(report: dict) -> str:
    lines = [f"rgbd_mask against the sim's exact masks (`scripts/rgbd_mask_check.py`: library "
             f"`{report['objects']}`, {report['trials_per_object']} random poses per object and "
             f"camera seed, camera seeds {', '.join(map(str, report['camera_seeds']))}, depth noise "
             f"on, the camera calibrated from the board): IoU median {report['median']:.3f}, "
             f"5th percentile {report['p5']:.3f}, min {report['min']:.3f} over {report['n']} frames "
             f"(targets {TARGET_MEDIAN} / {TARGET_P5}); frames without a mask: "
             f"{sum(report['refused'].values())}.", '',
             '| object | frames | IoU median | IoU 5th percentile | IoU min | height error median (mm) |',
             '|---|---|---|---|---|---|']
    for name, r in report['per_object'].items():
        h = '-' if r['height_error_mm_median'] is None else f"{r['height_error_mm_median']:+.1f}"
        lines.append(f"| {name} | {r['n']} | {r['median']:.3f} | {r['p5']:.3f} | {r['min']:.3f} | {h} |")
    return '\n'.join(lines) + '\n'


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--objects', default='novel', help='object library')
    parser.add_argument('--trials', type=int, default=25, help='random poses per object and seed')
    parser.add_argument('--seeds', default='0,1', help='camera seeds, comma-separated')
    parser.add_argument('--out', default='out/rgbd_mask_check.json')
    args = parser.parse_args()
    report = run(args.objects, args.trials, [int(s) for s in args.seeds.split(',') if s.strip()])
    print(markdown(report))
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2) + '\n')
    print(f'wrote {out}')
    return 0 if report['within_targets'] else 1


if __name__ == '__main__':
    raise SystemExit(main())
