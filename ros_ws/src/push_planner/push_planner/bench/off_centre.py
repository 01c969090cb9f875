"""Masks of every library object at seeded off-centre poses, for the benchmarks of what the planner
reads off one mask (`bench_symmetry`, `bench_vcom`).

For each object of the training, validation and symmetric libraries, in library order: `poses`
poses with the centroid uniform in |x|, |y| <= LIMIT (off-centre, where the camera's parallax shows
the walls) and a uniform yaw, drawn from one seeded generator; the mask rendered by the simulator.
"""
from __future__ import annotations

import numpy as np

from push_perception.geometry import CameraModel, mask_state
from push_sim.objects import library_path, load_objects
from push_sim.world import PushWorld

LIBRARIES = ('train', 'validation', 'symmetric')
LIMIT = 0.21


def library_poses(poses: int, seed: int = 0):
    """Yields (library, spec, camera, MaskState of the mask, true centroid (2,)) per pose."""
    world = PushWorld('fast')
    rng = np.random.default_rng(seed)
    try:
        for lib in LIBRARIES:
            for spec in load_objects(library_path(lib)):
                for _ in range(poses):
                    world.reset(spec, (*rng.uniform(-LIMIT, LIMIT, 2), rng.uniform(-np.pi, np.pi)))
                    camera = CameraModel.from_dict(world.camera_info())
                    yield lib, spec, camera, mask_state(world.render_mask(), camera), world.centroid()
    finally:
        world.close()
