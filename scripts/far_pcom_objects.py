"""Write an object YAML whose PCOMs lie far from the centroid: a stress set for tuning.

Random PCOMs (push_sim.objects.sample_pcom) fall anywhere in the shrunk hull, so few trials of a
library have the PCOM near its edge, where the PPE's estimate is furthest off and stage 1's
straight pushes cannot show it. This writes every object of a library (default: validation, the
tuning shapes) `--directions` times, each with a fixed PCOM `--fraction` of the way from the
centroid to the convex hull's boundary, along evenly spaced directions of the object frame.

    python scripts/far_pcom_objects.py --out far.yaml
    ros2 run push_planner evaluate --objects far.yaml --trials 10 --seed 3 --out out/far/full
"""
from __future__ import annotations

import argparse

import numpy as np
import yaml

from push_sim import shapes
from push_sim.objects import library_path, load_objects


def hull_reach(hull: np.ndarray, origin: np.ndarray, direction: np.ndarray) -> float:
    """Distance from `origin` (inside the convex `hull`) to its boundary along the unit `direction`."""
    best = np.inf
    for a, b in zip(hull, np.roll(hull, -1, axis=0)):
        edge = b - a
        m = np.column_stack([direction, -edge])
        if abs(np.linalg.det(m)) < 1e-12:
            continue
        t, s = np.linalg.solve(m, a - origin)
        if t > 0 and -1e-9 <= s <= 1 + 1e-9:
            best = min(best, t)
    return float(best)


def far_variants(spec, directions: int, fraction: float) -> list[dict]:
    """The spec as YAML dicts, one per direction, with a fixed far PCOM offset."""
    hull, c = shapes.convex_hull(spec.footprint()), spec.centroid()
    out = []
    for k in range(directions):
        angle = 2 * np.pi * k / directions
        d = np.array([np.cos(angle), np.sin(angle)])
        offset = fraction * hull_reach(hull, c, d) * d
        entry = spec.to_dict()
        entry.update(name=f'{spec.name}_far{k}', pcom=[round(float(v), 4) for v in offset])
        out.append(entry)
    return out


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--objects', default='validation', help='library name (default: validation)')
    p.add_argument('--directions', type=int, default=4)
    p.add_argument('--fraction', type=float, default=0.75, help='of the way to the hull boundary')
    p.add_argument('--out', required=True)
    args = p.parse_args(argv)
    specs = load_objects(library_path(args.objects))
    entries = [e for s in specs for e in far_variants(s, args.directions, args.fraction)]
    with open(args.out, 'w') as f:
        f.write(f'# {len(entries)} objects of the {args.objects} library with far PCOMs '
                f'(scripts/far_pcom_objects.py, fraction {args.fraction})\n')
        yaml.safe_dump({'objects': entries}, f, sort_keys=False)


if __name__ == '__main__':
    main()
