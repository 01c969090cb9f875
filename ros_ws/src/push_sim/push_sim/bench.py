"""Benchmark of PushWorld: ms per push (arm and fast mode) and per rendered mask, and per arm push
while the sim node's RGB view is rendered at its default 2 Hz (what a /sim/scene_image subscriber
costs; without one the node renders nothing, so `push_arm_ms` is the rate it pushes at).

A push here is the data-generation convention: start 1 cm before the pusher's first contact,
end 2.5 cm beyond it, through the centroid of a box, alternating direction. Prints JSON lines
{"name", "value", "unit"} on stdout.
"""
import argparse
import json
import time

import numpy as np

from push_perception.cli import parse_strict
from push_sim import objects
from push_sim.world import PUSHER_RADIUS, PushWorld


def _pushes(world: PushWorld, n: int) -> float:
    """Seconds per push, averaged over n pushes of the convention (2.5 cm past contact)."""
    elapsed = 0.0
    for k in range(n):
        c = world.centroid()
        poly = world.footprint()
        sign = 1.0 if k % 2 == 0 else -1.0
        edge = poly[:, 0].min() if sign > 0 else poly[:, 0].max()
        contact = edge - sign * PUSHER_RADIUS
        start = np.array([contact - sign * 0.01, c[1]])
        end = np.array([contact + sign * 0.025, c[1]])
        t0 = time.perf_counter()
        out = world.push(start, end)
        elapsed += time.perf_counter() - t0
        if not out.ok:
            raise RuntimeError(out.reason)
    return elapsed / n


def _scene_every(world: PushWorld, period: float):
    """An observer that renders the RGB view every `period` s of wall time, as the node does."""
    last = [0.0]

    def observe():
        if time.monotonic() - last[0] >= period:
            last[0] = time.monotonic()
            world.render_scene()
    return observe


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--pushes', type=int, default=20, help='pushes per mode')
    parser.add_argument('--masks', type=int, default=50, help='masks to render')
    args = parse_strict(parser, argv)
    spec = {s.name: s for s in objects.load_objects(objects.library_path('train'))}['box_long']
    results = []
    for mode in ('fast', 'arm'):
        world = PushWorld(mode)
        world.reset(spec, (0.0, 0.0, 0.0), (0.0, 0.0))
        results.append((f'push_{mode}_ms', 1e3 * _pushes(world, args.pushes), 'ms'))
        if mode == 'arm':
            world.observer = _scene_every(world, 0.5)
            results.append(('push_arm_with_scene_view_2hz_ms', 1e3 * _pushes(world, args.pushes), 'ms'))
            world.observer = None
        if mode == 'fast':
            t0 = time.perf_counter()
            for _ in range(args.masks):
                world.render_mask()
            mask_ms = 1e3 * (time.perf_counter() - t0) / args.masks
            results.append(('mask_fast_ms', mask_ms, 'ms'))
            results.append(('push_plus_mask_fast_ms', results[0][1] + mask_ms, 'ms'))
        world.close()
    for name, value, unit in results:
        print(json.dumps({'name': name, 'value': round(value, 3), 'unit': unit}), flush=True)


if __name__ == '__main__':
    main()
