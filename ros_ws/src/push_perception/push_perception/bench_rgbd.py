"""Synthetic RGB-D frames of a camera over the table, and `bench_rgbd_mask`: the IoU and the time
per frame of `rgbd_segment` on them (`python -m push_perception.bench_rgbd --out FILE`).

The scene: a pinhole camera (640x480, fx 615, 0.62-1.30 m above the table, tilted a few degrees)
over a textured table with prisms (boxes, cylinders, polygons, or a bar floating above the
table: an arm) lit by a directional light with hard shadows. `render` ray-casts the pixel
centres (the exact mask: the pixels whose centre ray meets the object first, like a
segmentation buffer) and 3x3 sub-samples near the prisms for the colour (anti-aliased edges);
`sensor_depth` turns the exact depth into a D435-like 16UC1 image: noise sigma = k z^2, 1 mm
steps, the foreground bleeding up to 1 px over edges, flying pixels and dropouts at edges, the
stereo occlusion band beside objects, holes, and a misregistration to the colour (the bench's
scenes: up to 1 px).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time

import cv2
import numpy as np

from push_perception.rgbd_segment import RgbdSegmenter, depth_to_metres

WIDTH, HEIGHT = 640, 480
FOCAL = 615.0
K = np.array([[FOCAL, 0.0, 319.5], [0.0, FOCAL, 239.5], [0.0, 0.0, 1.0]])
LIGHT = np.array([0.35, 0.25, 1.0]) / np.linalg.norm([0.35, 0.25, 1.0])   # towards the light
TABLE_RGB = np.array([168.0, 158.0, 140.0])
SUBSAMPLES = 3
STEREO_BASELINE = 0.05     # m, of the D435's imagers
L_SHAPE = np.array([[0.0, 0.0], [0.08, 0.0], [0.08, 0.03], [0.03, 0.03], [0.03, 0.07], [0.0, 0.07]])


@dataclasses.dataclass(frozen=True)
class Prism:
    """A vertical prism: a counter-clockwise footprint (N, 2) in `table` from z0 to z1 (m)."""

    footprint: np.ndarray
    z1: float
    rgb: tuple = (40.0, 90.0, 180.0)
    z0: float = 0.0


def box(x: float, y: float, yaw: float, length: float, width: float, height: float, **kw) -> Prism:
    """A length x width box centred at (x, y), turned by yaw; `kw`: Prism's rgb, z0."""
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * [length / 2, width / 2]
    return polygon(corners, x, y, yaw, height, **kw)


def cylinder(x: float, y: float, radius: float, height: float, sides: int = 48, **kw) -> Prism:
    """A cylinder (a regular `sides`-gon prism) centred at (x, y)."""
    a = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    return polygon(radius * np.column_stack([np.cos(a), np.sin(a)]), x, y, 0.0, height, **kw)


def polygon(vertices, x: float, y: float, yaw: float, height: float, **kw) -> Prism:
    """The counter-clockwise `vertices` (N, 2), their mean moved to (x, y) and turned by yaw."""
    v = np.asarray(vertices, dtype=float)
    v = v - v.mean(axis=0)
    c, s = math.cos(yaw), math.sin(yaw)
    return Prism(v @ np.array([[c, s], [-s, c]]) + [x, y], height, **kw)


def look_at(eye, target=(0.0, 0.0, 0.0)) -> np.ndarray:
    """4x4 pose of `camera_optical` in `table` at `eye` looking at `target`, image x along table +x."""
    eye = np.asarray(eye, dtype=float)
    z = np.asarray(target, dtype=float) - eye
    z /= np.linalg.norm(z)
    y = np.cross(z, [1.0, 0.0, 0.0])
    y /= np.linalg.norm(y)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([np.cross(y, z), y, z])
    T[:3, 3] = eye
    return T


def tilted_pose(tilt_deg: float, azimuth_deg: float = 0.0, height: float = 0.68) -> np.ndarray:
    """A camera `height` above the table centre's vertical, looking at a point `tilt_deg` off it."""
    off = height * math.tan(math.radians(tilt_deg))
    a = math.radians(azimuth_deg)
    return look_at((-off * math.cos(a), -off * math.sin(a), height))


def _rays(pose: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(N, 3) directions in `table` of the pixels (u, v), scaled to unit optical-axis depth."""
    xn, yn = (u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1]
    return np.column_stack([xn, yn, np.ones_like(xn)]) @ pose[:3, :3].T


def _inside(px: np.ndarray, py: np.ndarray, poly: np.ndarray) -> np.ndarray:
    inside = np.zeros(px.shape, bool)
    for (ax, ay), (bx, by) in zip(poly, np.roll(poly, -1, axis=0)):
        crosses = (ay > py) != (by > py)
        with np.errstate(divide='ignore', invalid='ignore'):
            inside ^= crosses & (px < (bx - ax) * (py - ay) / (by - ay) + ax)
    return inside


def _hit(origin: np.ndarray, d: np.ndarray, prism: Prism):
    """(t, normal index) of the first hit of rays origin + t d with the prism (t = inf if none);
    the index is -1 for the top face, else the side's edge."""
    t_best = np.full(len(d), np.inf)
    face = np.full(len(d), -2)
    with np.errstate(divide='ignore', invalid='ignore'):
        t = (prism.z1 - origin[..., 2]) / d[:, 2]
        x, y = origin[..., 0] + t * d[:, 0], origin[..., 1] + t * d[:, 1]
        ok = (t > 1e-9) & _inside(x, y, prism.footprint)
        t_best[ok], face[ok] = t[ok], -1
        for i, (a, b) in enumerate(zip(prism.footprint, np.roll(prism.footprint, -1, axis=0))):
            e = b - a
            w0, w1 = a[0] - origin[..., 0], a[1] - origin[..., 1]
            det = -d[:, 0] * e[1] + e[0] * d[:, 1]
            t = (-w0 * e[1] + e[0] * w1) / det
            s = (d[:, 0] * w1 - d[:, 1] * w0) / det
            z = origin[..., 2] + t * d[:, 2]
            ok = (t > 1e-9) & (s >= 0) & (s <= 1) & (z >= prism.z0) & (z <= prism.z1) & (t < t_best)
            t_best[ok], face[ok] = t[ok], i
    return t_best, face


def _face_shade(prism: Prism, face: np.ndarray) -> np.ndarray:
    e = np.roll(prism.footprint, -1, axis=0) - prism.footprint
    normals = np.column_stack([e[:, 1], -e[:, 0], np.zeros(len(e))])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.vstack([normals, [0.0, 0.0, 1.0]])            # index -1: the top
    return 0.45 + 0.55 * np.clip(normals[face] @ LIGHT, 0.0, None)


def _table_rgb(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    grain = 0.06 * np.sin(2 * np.pi * x / 0.05 + 2.5 * np.sin(2 * np.pi * y / 0.21)) \
        + 0.03 * np.sin(2 * np.pi * (x + 0.7 * y) / 0.013)
    return TABLE_RGB * (1.0 + grain)[:, None]


def _shade_rays(pose, prisms, boxes, u, v, shadow: float):
    """Colour (N, 3), depth (N,) and prism index (N,; -1 = table) of the rays through (u, v);
    a prism is tested only on the rays inside its pixel box (it and its shadow)."""
    d = _rays(pose, u, v)
    origin = pose[:3, 3]
    t_best = -origin[2] / d[:, 2]
    which = np.full(len(d), -1)
    faces = np.full(len(d), -2)
    near = [np.flatnonzero((u >= u0 - 1) & (u <= u1 + 1) & (v >= v0 - 1) & (v <= v1 + 1))
            for u0, u1, v0, v1 in boxes]
    for k, (prism, idx) in enumerate(zip(prisms, near)):
        t, face = _hit(origin, d[idx], prism)
        closer = t < t_best[idx]
        idx = idx[closer]
        t_best[idx], which[idx], faces[idx] = t[closer], k, face[closer]
    points = origin + t_best[:, None] * d
    rgb = _table_rgb(points[:, 0], points[:, 1])
    if shadow > 0:
        for prism, idx in zip(prisms, near):
            idx = idx[which[idx] < 0]
            t, _ = _hit(points[idx], np.broadcast_to(LIGHT, (len(idx), 3)), prism)
            rgb[idx[np.isfinite(t)]] *= 1.0 - shadow
    for k, prism in enumerate(prisms):
        on = which == k
        rgb[on] = np.asarray(prism.rgb) * _face_shade(prism, faces[on])[:, None]
    return rgb, t_best, which


def _bbox(pose, prism: Prism, margin: int):
    """Pixel bounds (u0, u1, v0, v1) of the prism and its shadow, clipped to the image."""
    drop = LIGHT[:2] / LIGHT[2]
    n = len(prism.footprint)
    pts = [np.column_stack([prism.footprint, np.full(n, z)]) for z in (prism.z0, prism.z1)]
    pts.append(np.column_stack([prism.footprint - prism.z1 * drop, np.zeros(n)]))
    p = (np.vstack(pts) - pose[:3, 3]) @ pose[:3, :3]
    p = p[p[:, 2] > 1e-3]
    if len(p) == 0:
        return 0, -1, 0, -1                       # behind the camera: an empty box
    uv = p[:, :2] / p[:, 2:3] * [K[0, 0], K[1, 1]] + K[:2, 2]
    u0, v0 = np.floor(uv.min(axis=0)).astype(int) - margin
    u1, v1 = np.ceil(uv.max(axis=0)).astype(int) + margin
    return max(u0, 0), min(u1, WIDTH - 1), max(v0, 0), min(v1, HEIGHT - 1)


@dataclasses.dataclass
class Frame:
    """One rendered view: colour (H, W, 3) uint8 (anti-aliased, noisy), exact depth (m, along the
    optical axis), labels (prism index per pixel centre, -1 = table), the pose."""

    color: np.ndarray
    depth: np.ndarray
    labels: np.ndarray
    pose: np.ndarray

    def mask(self, index: int = 0) -> np.ndarray:
        """The exact 0/255 mask of prism `index`."""
        return np.where(self.labels == index, 255, 0).astype(np.uint8)


def render(pose: np.ndarray, prisms, rng: np.random.Generator, shadow: float = 0.3,
           color_noise: float = 2.5, blur: float = 0.6) -> Frame:
    """Ray-cast the scene: pixel centres everywhere, 3x3 sub-samples for the colour near prisms."""
    boxes = [_bbox(pose, prism, 3) for prism in prisms]
    v, u = np.mgrid[0:HEIGHT, 0:WIDTH].astype(float)
    rgb, depth, which = _shade_rays(pose, prisms, boxes, u.ravel(), v.ravel(), 0.0)
    color = rgb.reshape(HEIGHT, WIDTH, 3)
    depth = depth.reshape(HEIGHT, WIDTH)
    labels = which.reshape(HEIGHT, WIDTH)
    offsets = (np.arange(SUBSAMPLES) - (SUBSAMPLES - 1) / 2) / SUBSAMPLES
    for u0, u1, v0, v1 in boxes:
        if u0 > u1 or v0 > v1:
            continue
        vv, uu = np.mgrid[v0:v1 + 1, u0:u1 + 1].astype(float)
        acc = np.zeros(vv.shape + (3,))
        for dv in offsets:
            for du in offsets:
                sub, sub_depth, sub_which = _shade_rays(pose, prisms, boxes, (uu + du).ravel(),
                                                        (vv + dv).ravel(), shadow)
                acc += sub.reshape(acc.shape)
                if du == 0 and dv == 0:
                    depth[v0:v1 + 1, u0:u1 + 1] = sub_depth.reshape(vv.shape)
                    labels[v0:v1 + 1, u0:u1 + 1] = sub_which.reshape(vv.shape)
        color[v0:v1 + 1, u0:u1 + 1] = acc / SUBSAMPLES ** 2
    if blur > 0:
        color = cv2.GaussianBlur(color, (0, 0), blur)
    color = color + rng.normal(0.0, color_noise, color.shape)
    return Frame(np.clip(np.rint(color), 0, 255).astype(np.uint8), depth, labels, pose)


def sensor_depth(depth: np.ndarray, rng: np.random.Generator, noise: float = 0.0025,
                 fatten: float = 0.5, flying: float = 0.15, dropout: float = 0.3,
                 occlusion_px: int = 8, holes: int = 6, shift=(0, 0)) -> np.ndarray:
    """A D435-like 16UC1 (mm, 0 = no reading) image of the exact depth (m): see the module doc;
    `shift` (rows, columns) is the depth's misregistration to the colour."""
    d = depth.astype(np.float64).copy()
    kernel = np.ones((3, 3), np.uint8)
    near, far = cv2.erode(d, kernel), cv2.dilate(d, kernel)
    edge = (far - d > 0.015) | (d - near > 0.015)     # a step to a neighbour: a discontinuity
    bleed = edge & (d - near > 0.015) & (rng.random(d.shape) < fatten)
    d[bleed] = near[bleed]
    fly = edge & (rng.random(d.shape) < flying)
    d[fly] = near[fly] + rng.random(int(fly.sum())) * (far[fly] - near[fly])
    d += rng.normal(0.0, 1.0, d.shape) * noise * d ** 2
    missing = edge & (rng.random(d.shape) < dropout)
    disparity = FOCAL * STEREO_BASELINE / depth   # px; hidden from the right imager: occluded
    for s in range(1, occlusion_px + 1):
        missing[:, :-s] |= disparity[:, s:] - disparity[:, :-s] > s
    for _ in range(holes):
        cv2.circle(missing.view(np.uint8), (int(rng.integers(WIDTH)), int(rng.integers(HEIGHT))),
                   int(rng.integers(1, 4)), 1, -1)
    mm = np.where(missing, 0, np.rint(d * 1000.0)).astype(np.uint16)
    return np.roll(mm, tuple(int(s) for s in shift), axis=(0, 1))


def random_object(rng: np.random.Generator, x: float, y: float) -> Prism:
    """A box, cylinder or L-shaped polygon 2-6 cm high, of a random colour, at (x, y)."""
    kind = rng.integers(3)
    h = float(rng.uniform(0.02, 0.06))
    rgb = tuple(rng.uniform(20, 235, 3))
    while np.linalg.norm(np.asarray(rgb) * 0.9 - TABLE_RGB) < 60:
        rgb = tuple(rng.uniform(20, 235, 3))
    yaw = float(rng.uniform(-np.pi, np.pi))
    if kind == 0:
        return box(x, y, yaw, rng.uniform(0.05, 0.12), rng.uniform(0.04, 0.08), h, rgb=rgb)
    if kind == 1:
        return cylinder(x, y, rng.uniform(0.025, 0.05), h, rgb=rgb)
    return polygon(L_SHAPE * rng.uniform(0.8, 1.4), x, y, yaw, h, rgb=rgb)


def random_scene(rng: np.random.Generator):
    """(pose, [object]) with a camera 0.62-1.30 m high (the sim's is 1.25 m), tilted 0-8 deg, and
    an object anywhere in view."""
    pose = tilted_pose(rng.uniform(0.0, 8.0), rng.uniform(-180, 180), rng.uniform(0.62, 1.30))
    return pose, [random_object(rng, rng.uniform(-0.2, 0.2), rng.uniform(-0.13, 0.13))]


def iou(a: np.ndarray, b: np.ndarray) -> float:
    """Intersection over union of two masks (non-zero = in); 1 for two empty ones."""
    a, b = a > 0, b > 0
    union = np.count_nonzero(a | b)
    return float(np.count_nonzero(a & b) / union) if union else 1.0


def bench_rgbd_mask(frames: int = 40, seed: int = 0) -> dict:
    """IoU against the exact mask, height error and time per 640x480 frame (one core) of
    `RgbdSegmenter.segment` (16UC1 conversion included) on `frames` random scenes, each seen twice
    (the first frame primes the still-scene check). Wall and CPU time per frame: on a shared
    machine the CPU time is the one-core cost."""
    threads = cv2.getNumThreads()
    cv2.setNumThreads(1)
    rng = np.random.default_rng(seed)
    warm = RgbdSegmenter()                        # loads the compiled kernel before any timing
    warm.set_camera(K, WIDTH, HEIGHT)
    warm.set_pose(tilted_pose(0.0))
    warm.segment(np.zeros((HEIGHT, WIDTH, 3), np.uint8), np.full((HEIGHT, WIDTH), 0.68, np.float32))
    ious, height_errors, times, cpu, refused = [], [], [], [], []
    try:
        for _ in range(frames):
            pose, prisms = random_scene(rng)
            frame = render(pose, prisms, rng)
            shift = rng.integers(-1, 2, 2)
            seg = RgbdSegmenter()
            seg.set_camera(K, WIDTH, HEIGHT)
            seg.set_pose(pose)
            for _ in range(2):
                raw = sensor_depth(frame.depth, rng, shift=shift)
                t0, c0 = time.perf_counter(), time.process_time()
                result = seg.segment(frame.color, depth_to_metres(raw, '16UC1'))
                times.append(time.perf_counter() - t0)
                cpu.append(time.process_time() - c0)
            if result.mask is None:
                refused.append(result.reason)
                ious.append(0.0)
                continue
            ious.append(iou(result.mask, frame.mask()))
            height_errors.append(abs(result.height - prisms[0].z1))
    finally:
        cv2.setNumThreads(threads)
    ious, times, cpu = np.array(ious), np.array(times) * 1e3, np.array(cpu) * 1e3
    return {'frames': frames, 'seed': seed, 'size': [WIDTH, HEIGHT],
            'iou': {'median': float(np.median(ious)), 'p5': float(np.percentile(ious, 5)),
                    'min': float(ious.min())},
            'height_error_mm': {'median': float(np.median(height_errors) * 1e3),
                                'max': float(np.max(height_errors) * 1e3)} if height_errors else None,
            'ms_per_frame': {'median': float(np.median(times)), 'p95': float(np.percentile(times, 95)),
                             'max': float(times.max())},
            'cpu_ms_per_frame': {'median': float(np.median(cpu)), 'p95': float(np.percentile(cpu, 95))},
            'refused': refused}


def main(args=None) -> None:
    """Prints the results as JSON lines {"name", "value", "unit"} (`make bench`); `--out` also
    writes them whole, the refusals' reasons included."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--out', help='JSON file for the whole results')
    parser.add_argument('--frames', type=int, default=40, help='random scenes (default 40)')
    parser.add_argument('--seed', type=int, default=0)
    opts = parser.parse_args(args)
    results = bench_rgbd_mask(opts.frames, opts.seed)
    if opts.out:
        with open(opts.out, 'w') as f:
            json.dump(results, f, indent=2)
    rows = [(f'rgbd_mask_iou_{k}', v, 'IoU') for k, v in results['iou'].items()]
    rows += [(f'rgbd_mask_height_error_{k}', v, 'mm') for k, v in (results['height_error_mm'] or {}).items()]
    rows += [(f'rgbd_mask_frame_{k}', v, 'ms') for k, v in results['ms_per_frame'].items()]
    rows += [(f'rgbd_mask_frame_cpu_{k}', v, 'ms') for k, v in results['cpu_ms_per_frame'].items()]
    rows.append(('rgbd_mask_refused_frames', float(len(results['refused'])), 'count'))
    for name, value, unit in rows:
        print(json.dumps({'name': name, 'value': round(value, 4), 'unit': unit}), flush=True)


if __name__ == '__main__':
    main()
