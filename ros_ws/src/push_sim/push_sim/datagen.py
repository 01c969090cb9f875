"""Data generation: sequences of random 2.5 cm pushes on randomised objects (seed paper, sec. III).

Each sequence takes one object from the library, randomises its size, aspect ratio and PCOM
(`objects.randomize`), places it at a random pose and applies 3 to 8 random pushes that follow
the paper's convention (the end lies 2.5 cm beyond the first contact). Pushes that leave the
object's pose unchanged are discarded and re-drawn. The schema of the shards is written down
once, in docs/ARCHITECTURE.md ("Dataset schema"). Shards are written whole and atomically, so an
interrupted run keeps what it finished, and a re-run resumes at the first missing shard.

    ros2 run push_sim datagen --sequences 57000 --workers 2 --out data/train
    ros2 run push_sim datagen --backend ray --ray-address auto --out data/train   # a Ray cluster
"""
import argparse
import json
import os
import pathlib
import time
from dataclasses import dataclass

import numpy as np

from push_perception import geometry
from push_perception.cli import parse_strict
from push_perception.contract import PUSH_WORKSPACE
from push_perception.dataset_schema import CROP_SIZE, T_MAX
from push_perception.transforms import wrap_angle
from push_sim import parallel
from push_sim.objects import library_path, load_objects, randomize

MIN_MOVE_M = 0.0005          # a push "changes the pose" if the object moves 0.5 mm ...
MIN_TURN_RAD = np.deg2rad(0.5)   # ... or turns 0.5 degrees
START_CLEARANCE = 0.02       # the pusher starts this far outside the object's bounding circle
POSE_RANGE = 0.12            # initial VCOM positions in [-POSE_RANGE, POSE_RANGE]^2
VIEW_LIMIT = 0.30            # a sequence ends when the VCOM leaves this square


@dataclass
class GenConfig:
    """What a data generation run does; recorded in meta.json."""

    sequences: int = 57000
    shard_size: int = 100
    seed: int = 0
    objects: str = ''            # object YAML; empty = the package's training library
    min_len: int = 3
    max_len: int = T_MAX
    mode: str = 'fast'


def sample_push(state: geometry.MaskState, rng: np.random.Generator, tries: int = 50):
    """A random push (start, end) aimed across the object, per the 2.5 cm convention; None if none fits."""
    rel = state.contour - state.vcom
    radius = float(np.linalg.norm(rel, axis=1).max())
    for _ in range(tries):
        theta = rng.uniform(-np.pi, np.pi)
        d = np.array([np.cos(theta), np.sin(theta)])
        perp = np.array([-d[1], d[0]])
        half_width = float(np.abs(rel @ perp).max())
        start = state.vcom + perp * rng.uniform(-0.9, 0.9) * half_width - d * (radius + START_CLEARANCE)
        end = geometry.push_end(start, d, state.contour, state.normals)
        if np.all(np.isfinite(end)) and np.all(np.abs(np.concatenate([start, end])) <= PUSH_WORKSPACE):
            return start, end
    return None


def _empty_sequence() -> dict:
    return {
        'action': np.zeros((T_MAX, 4), np.float32),
        'vcom': np.zeros((T_MAX, 2), np.float32), 'vcom_next': np.zeros((T_MAX, 2), np.float32),
        'pcom': np.zeros((T_MAX, 2), np.float32), 'pcom_next': np.zeros((T_MAX, 2), np.float32),
        'pose': np.zeros((T_MAX, 3), np.float32), 'pose_next': np.zeros((T_MAX, 3), np.float32),
        'contact': np.zeros((T_MAX, 2), np.float32), 'normal': np.zeros((T_MAX, 2), np.float32),
        'area': np.zeros(T_MAX, np.float32), 'delta': np.zeros((T_MAX, 3), np.float32),
        'crop': np.zeros((T_MAX, CROP_SIZE, CROP_SIZE), bool), 'crop_next': np.zeros((T_MAX, CROP_SIZE, CROP_SIZE), bool),
    }


def record_sequence(world, camera, spec, rng: np.random.Generator, length: int):
    """Push one randomised object `length` times; returns (arrays, steps) or None if it failed."""
    variant = randomize(spec, rng)
    yaw = rng.uniform(-np.pi, np.pi)
    c, s = np.cos(yaw), np.sin(yaw)
    centroid = np.asarray(variant.centroid())
    target = rng.uniform(-POSE_RANGE, POSE_RANGE, size=2)
    origin = target - np.array([[c, -s], [s, c]]) @ centroid      # put the centroid at `target`
    world.reset(variant, (origin[0], origin[1], yaw), np.asarray(variant.pcom))
    mask = world.render_mask()
    state = geometry.mask_state(mask, camera)
    seq, t, attempts = _empty_sequence(), 0, 0
    while t < length and attempts < 4 * length and state.valid:
        attempts += 1
        push = sample_push(state, rng)
        if push is None:
            break
        start, end = push
        contact = geometry.first_contacts(state.contour, state.normals, start[None], end[None])
        pcom, pose = world.true_pcom(), np.asarray(world.object_pose())
        outcome = world.push(start, end)
        if not outcome.ok:
            break
        pose_next = np.asarray(world.object_pose())
        mask_next = world.render_mask()
        state_next = geometry.mask_state(mask_next, camera)
        turn = wrap_angle(pose_next[2] - pose[2])
        if np.linalg.norm(pose_next[:2] - pose[:2]) < MIN_MOVE_M and abs(turn) < MIN_TURN_RAD:
            continue                                   # the push did not change the pose
        if not state_next.valid:
            break
        seq['action'][t] = np.concatenate([start, end])
        seq['vcom'][t], seq['vcom_next'][t] = state.vcom, state_next.vcom
        seq['pcom'][t], seq['pcom_next'][t] = pcom, world.true_pcom()
        seq['pose'][t], seq['pose_next'][t] = pose, pose_next
        seq['contact'][t], seq['normal'][t] = contact.point[0], contact.normal[0]
        seq['area'][t] = state.area
        seq['delta'][t] = [*(state_next.vcom - state.vcom), turn]
        seq['crop'][t] = geometry.table_crop(mask, camera, state.vcom) > 0
        seq['crop_next'][t] = geometry.table_crop(mask_next, camera, state.vcom) > 0
        t += 1
        mask, state = mask_next, state_next
        if np.any(np.abs(state.vcom) > VIEW_LIMIT):
            break
    return (seq, t) if t >= min(3, length) else None


def shard_seed(base_seed: int, index: int) -> int:
    return base_seed * 100003 + index


def make_shard(cfg: GenConfig, index: int, count: int) -> dict:
    """`count` sequences of shard `index`, generated from its own seed."""
    from push_sim.world import PushWorld
    rng = np.random.default_rng(shard_seed(cfg.seed, index))
    specs = load_objects(cfg.objects or library_path('train'))
    world = PushWorld(mode=cfg.mode)
    camera = geometry.CameraModel.from_dict(world.camera_info())
    names, lens, seqs = [], [], []
    try:
        while len(seqs) < count:
            spec = specs[rng.integers(len(specs))]
            result = record_sequence(world, camera, spec, rng, int(rng.integers(cfg.min_len, cfg.max_len + 1)))
            if result is not None:
                names.append(spec.name)
                lens.append(result[1])
                seqs.append(result[0])
    finally:
        world.close()
    shard = {key: np.stack([s[key] for s in seqs]) for key in seqs[0]}
    shard['object'] = np.array(names)
    shard['len'] = np.array(lens, np.int16)
    return shard


def _shard_job(job) -> tuple[int, dict]:
    cfg, index, count = job
    return index, make_shard(cfg, index, count)


def write_shard(out: pathlib.Path, index: int, shard: dict) -> int:
    """Writes shard `index` whole (atomic rename); returns its pushes."""
    path = out / f'shard_{index:05d}.npz'
    tmp = path.with_name(path.stem + '.tmp.npz')
    np.savez_compressed(tmp, **shard)
    os.replace(tmp, path)
    return int(shard['len'].sum())


def generate(cfg: GenConfig, out: pathlib.Path, workers: int, backend: str = 'local',
             ray_address: str | None = None) -> dict:
    """Write every missing shard of `cfg` into `out`; returns counts and timing. The workers
    (a local pool or Ray tasks, push_sim.parallel) make the shards; this process writes each one
    as it arrives, so a run stopped or a worker lost keeps every finished shard."""
    from tqdm import tqdm
    out.mkdir(parents=True, exist_ok=True)
    (out / 'meta.json').write_text(json.dumps(vars(cfg), indent=2))
    n_shards = -(-cfg.sequences // cfg.shard_size)
    jobs = [(cfg, k, min(cfg.shard_size, cfg.sequences - k * cfg.shard_size))
            for k in range(n_shards) if not (out / f'shard_{k:05d}.npz').exists()]
    start, pushes = time.monotonic(), 0
    results = parallel.imap_unordered(_shard_job, jobs, backend, workers, ray_address)
    bar = tqdm(results, total=len(jobs), unit='shard', desc=f'datagen ({backend}) -> {out}')
    for index, shard in bar:
        pushes += write_shard(out, index, shard)
        bar.set_postfix(pushes=pushes)
    seconds = time.monotonic() - start
    run = {'shards_written': len(jobs), 'pushes': pushes, 'seconds': seconds, 'workers': workers,
           'backend': backend, 'pushes_per_second': pushes / seconds if seconds > 0 else 0.0}
    record_run(out, run)
    return run


def record_run(out: pathlib.Path, run: dict) -> dict:
    """Append `run` to out/stats.json and refresh the totals on disk (sequences, pushes)."""
    path = out / 'stats.json'
    stats = json.loads(path.read_text()) if path.exists() else {'runs': []}
    stats['runs'].append(run)
    lens = [np.load(f)['len'] for f in sorted(out.glob('shard_*[0-9].npz'))]
    stats['sequences'] = int(sum(len(x) for x in lens))
    stats['pushes'] = int(sum(int(x.sum()) for x in lens))
    stats['generation_seconds'] = float(sum(r['seconds'] for r in stats['runs']))
    path.write_text(json.dumps(stats, indent=2))
    return stats


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--sequences', type=int, default=GenConfig.sequences, help='sequences in all')
    parser.add_argument('--shard-size', type=int, default=GenConfig.shard_size)
    parser.add_argument('--seed', type=int, default=GenConfig.seed)
    parser.add_argument('--objects', default='', help='object YAML (default: the training library)')
    parser.add_argument('--workers', type=int, default=os.cpu_count() or 1)
    parser.add_argument('--out', default='data/train', help='output folder of shards')
    parser.add_argument('--backend', choices=parallel.BACKENDS, default='local',
                        help='local process pool, or Ray tasks (make setup-ray)')
    parser.add_argument('--ray-address', default=None,
                        help="Ray cluster to join ('auto', 'ray://HOST:10001'); default: start a "
                             'local Ray instance with --workers CPUs')
    args = parse_strict(parser, argv)
    if parallel.unavailable(args.backend):
        parser.error(parallel.unavailable(args.backend))
    cfg = GenConfig(sequences=args.sequences, shard_size=args.shard_size, seed=args.seed,
                    objects=str(pathlib.Path(args.objects).resolve()) if args.objects else '')
    stats = generate(cfg, pathlib.Path(args.out), args.workers, args.backend, args.ray_address)
    print(json.dumps(stats))


if __name__ == '__main__':
    main()
