"""How far the FDE's prediction of one push lies from the simulator's outcome, library by library.

Stage 2 ranks pushes by the FDE's predicted change, so on shapes the FDE never saw its error per
push bounds how precisely one push places the object: the planner stops inside a yaw window of
+-(orientation tolerance - stop margin). For every object of the training, validation and novel
libraries: POSES seeded poses (the PCOM drawn as the object's YAML says), PUSHES uniform pushes
per pose re-projected as the planner re-projects its candidates (`stage2.reproject`), each from
the same state; the FDE's prediction given the true PCOM (the model's own error, not the PPE's)
against the outcome, defined as the training data define it (the VCOM's move between the masks,
the true turn). Prints bench lines per library: RMS error of the turn (deg) and of the VCOM's
move (mm), the RMS turn and move themselves (the errors of predicting no change); per object, the
turn's RMS error; and the planner's yaw window.
`python -m push_planner.bench.bench_fde_shapes [--poses N] [--pushes K] [--models DIR]`
"""
from __future__ import annotations

import argparse
import functools
import math

import numpy as np
import torch

from push_perception.cli import parse_strict
from push_perception.geometry import CameraModel, fde_features, mask_state
from push_perception.shape_profile import profile_of
from push_perception.transforms import wrap_angle
from push_planner.models.fde import load_fde, with_shape_samples
from push_planner.planning.limits import start_clearance
from push_planner.planning.stage2 import in_workspace, reproject, uniform_actions
from push_planner.planning.two_stage import PlannerConfig
from push_sim.objects import library_path, load_objects
from push_sim.world import PushWorld
from push_planner.bench.emit import emit

LIBRARIES = ('train', 'validation', 'novel')
POSES, PUSHES = 6, 8
POSE_LIMIT = 0.12                # centroid within |x|, |y| <= this (m): the data's pose range


def made_pushes(spec, poses: int, pushes: int, rng: np.random.Generator, world):
    """Per seeded pose of `spec`: (mask, camera, state, true PCOM, (ends, contacts, normals) of the
    pushes made from it, each from the same state, and their observed (dx, dy, dyaw) (K, 3))."""
    for _ in range(poses):
        world.reset(spec, (*rng.uniform(-POSE_LIMIT, POSE_LIMIT, 2), rng.uniform(-np.pi, np.pi)), rng=rng)
        camera = CameraModel.from_dict(world.camera_info())
        mask = world.render_mask()
        state = mask_state(mask, camera)
        starts, d = uniform_actions(state, 4 * pushes, rng)
        starts, ends, contacts, normals, kept = reproject(state, starts, d, clearance=start_clearance(camera))
        made, observed, pcom = [], [], world.true_pcom()
        saved, yaw = world.save_state(), world.object_pose()[2]
        try:
            for i in np.flatnonzero(kept & in_workspace(starts, ends))[:pushes]:
                world.restore_state(saved)
                if not world.push(starts[i], ends[i]).ok:
                    continue
                after = mask_state(world.render_mask(), camera)
                if after.valid:
                    made.append(i)
                    observed.append([*(after.vcom - state.vcom), wrap_angle(world.object_pose()[2] - yaw)])
        finally:
            world.discard_state(saved)
        yield (mask, camera, state, pcom, (ends[made], contacts[made], normals[made]),
               np.asarray(observed, float).reshape(-1, 3))


@torch.inference_mode()
def predicted_changes(fde, mask, camera, state, pcom, made) -> np.ndarray:
    """(K, 3) the FDE's predictions of the pushes made = (ends, contacts, normals); an FDE that also
    reads the outline (models/shape_fde) gets it from `mask`."""
    feats = fde_features(*made, state.vcom, pcom, state.area)
    if fde.shape_samples:
        feats = with_shape_samples(feats, profile_of(mask, camera, state.vcom), fde.shape_samples)
    return fde(torch.from_numpy(feats)).double().numpy()


def push_errors(fde, spec, poses: int, pushes: int, rng: np.random.Generator, world) -> np.ndarray:
    """(M, 6) predicted (dx, dy, dyaw) and observed (dx, dy, dyaw) of the pushes made on `spec`."""
    rows = [np.hstack([predicted_changes(fde, mask, camera, state, pcom, made), observed])
            for mask, camera, state, pcom, made, observed in made_pushes(spec, poses, pushes, rng, world)
            if len(observed)]
    return np.concatenate(rows).reshape(-1, 6) if rows else np.zeros((0, 6))


def turn_errors_deg(rows: np.ndarray) -> np.ndarray:
    """(M,) predicted minus observed turn (deg) of `push_errors` rows."""
    return np.degrees(wrap_angle(rows[:, 2] - rows[:, 5]))


_emit = functools.partial(emit, digits=3)


def fde_and_world(parser: argparse.ArgumentParser, argv) -> tuple:
    """Adds --models and --seed to `parser` and parses argv: (args, the FDE of --models, an rng
    seeded with --seed, a fast PushWorld), torch on one thread."""
    parser.add_argument('--models', default='models', help='folder of fde.pt')
    parser.add_argument('--seed', type=int, default=0)
    args = parse_strict(parser, argv)
    torch.set_num_threads(1)
    return args, load_fde(f'{args.models}/fde.pt'), np.random.default_rng(args.seed), PushWorld('fast')


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--poses', type=int, default=POSES, help='poses per object')
    parser.add_argument('--pushes', type=int, default=PUSHES, help='pushes per pose')
    args, fde, rng, world = fde_and_world(parser, argv)
    try:
        for lib in LIBRARIES:
            every = []
            for spec in load_objects(library_path(lib)):
                r = push_errors(fde, spec, args.poses, args.pushes, rng, world)
                every.append(r)
                turn = turn_errors_deg(r)
                _emit(f'fde_turn_rms_error_{lib}/{spec.name}', math.sqrt(np.mean(turn ** 2)), 'deg')
            r = np.concatenate(every)
            turn = turn_errors_deg(r)
            _emit(f'fde_turn_rms_error_{lib}', math.sqrt(np.mean(turn ** 2)), 'deg')
            _emit(f'fde_move_rms_error_{lib}', 1000 * math.sqrt(np.mean(((r[:, :2] - r[:, 3:5]) ** 2).sum(1))), 'mm')
            _emit(f'observed_turn_rms_{lib}', np.degrees(math.sqrt(np.mean(r[:, 5] ** 2))), 'deg')
            _emit(f'observed_move_rms_{lib}', 1000 * math.sqrt(np.mean((r[:, 3:5] ** 2).sum(1))), 'mm')
            _emit(f'fde_pushes_{lib}', len(r), 'count')
    finally:
        world.close()
    cfg = PlannerConfig()
    _emit('planner_yaw_window_half_width', cfg.orientation_tolerance_deg - cfg.stop_margin_deg, 'deg')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
