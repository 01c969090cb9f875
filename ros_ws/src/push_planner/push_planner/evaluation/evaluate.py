"""`ros2 run push_planner evaluate`: the paper's evaluation protocol (sec. III) for one or all methods.

Per object (default: push_sim's novel library) `--trials` seeded trials (trials.py) with random
initial and target poses; stage 1 until the position region, then at most 26 stage-2 pushes; goal
region +-5 cm, +-10 deg (`--position-tolerance`, `--orientation-tolerance`: another region, planned
for with the margins that go with it, planning/tolerances.py, and scored at), judged on the
simulator's ground truth (metrics.py). Fast path (default):
run_episode in `--workers` spawned processes, one PushWorld (fast mode) each, or in Ray tasks
(`--backend ray`, push_sim.parallel); each finished trial is journaled (journal.py), so a stopped
run resumes where it was, on either backend, with the same trials.jsonl. `--via-ros`: the
node graph over DDS (trials.RosTrialRunner). `--compare-paths N`: N trials through both paths,
agreement of outcome in compare.json. Symmetric objects are scored modulo their YAML symmetry;
every failed trial gets one cause (failures.py); acc, efforts and stage-2 pushes carry 95 %
intervals (statistics.py).

Writes to --out (default out/eval/<method>): results.json (docs/INTERFACES.md "Evaluation output" plus
more keys), trials.jsonl (one record per trial) and results.md; with `--method all` or several
methods (`--method paper,full`), one folder per method under --out (default out/eval) and
summary.json + summary.md there. Several methods on the fast path share one worker pool, their
trials queued method after method; the oracle-model methods run the first `--oracle-trials` trials
per object of the same sequence (paired).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import pathlib
import sys
import time

import numpy as np
import torch
from tqdm import tqdm

from push_perception.cli import parse_strict
from push_perception.transforms import wrap_angle
from push_planner.evaluation import failures, metrics
from push_planner.evaluation.journal import TrialJournal, result_from_json, trial_key
from push_planner.evaluation.methods import METHODS, Models, method_config, run_fast_trial
from push_planner.evaluation.oracle_model import DEFAULT_CANDIDATES, candidates_per_decision
from push_planner.evaluation.results_table import method_table, summary_table
from push_planner.evaluation.trial_bag import RECORD_MODES, should_record, write_trial_bag
from push_planner.evaluation.trials import (Hardware, RosTrialRunner, TrialResult, TrialSpec,
                                            make_trials)
from push_planner.models.weights import WeightsError, models_dir as default_models_dir, read_info
from push_planner.planning.presets import parse_overrides, preset_config
from push_planner.planning.tolerances import tolerance_overrides
from push_sim import parallel
from push_sim.objects import LIBRARIES, library_path, load_objects

ROS_METHODS = ('full', 'random', 'no-ppe', 'paper', 'paper-random', 'paper-no-ppe')
DEFAULT_DOMAIN_ID = 77
PAPER_REGION = (metrics.POSITION_TOLERANCE, metrics.ORIENTATION_TOLERANCE_DEG)

_worker: dict = {}


def _init_worker(models_dir: str, specs: list) -> None:
    """Pool initializer: one PushWorld and one set of models per worker process."""
    from push_sim.world import PushWorld
    torch.set_num_threads(1)
    _worker.update(world=PushWorld('fast'), models=Models.load(models_dir),
                   specs={s.name: s for s in specs})


def _run_in_worker(job) -> tuple[tuple[int, int], TrialResult]:
    position, method, trial, candidates, seed, oracle_candidates, record, overrides, heights = job
    w = _worker
    spec = w['specs'][trial.object_name]
    result = run_fast_trial(w['world'], w['models'], METHODS[method], trial, spec, candidates, seed,
                            oracle_candidates, record, with_height(overrides, spec) if heights else overrides)
    result.final_tilt_deg = math.degrees(w['world'].tilt())     # a tip-over, whoever noticed it
    return position, result


def with_height(overrides: dict, spec) -> dict:
    """The planner overrides of one trial (`--tipping`): the object's height as the planner's
    `object_height` (what the RGB-D camera measures on hardware), unless `--set object_height=`
    fixes it."""
    return {'object_height': float(spec.height), **overrides}


@dataclasses.dataclass
class FastRun:
    """One method's trials in run_methods; journal and record as in run_fast."""

    method: str
    trials: list[TrialSpec]
    journal: TrialJournal | None = None
    record: tuple[str, str] | None = None


def run_fast(method: str, trials: list[TrialSpec], specs: list, models_dir, candidates: int,
             seed: int, oracle_candidates: int, workers: int = 1, progress: bool = True,
             backend: str = 'local', ray_address: str | None = None,
             journal: TrialJournal | None = None, record: tuple[str, str] | None = None,
             overrides: dict | None = None, tolerance: tuple = PAPER_REGION) -> list:
    """TrialResults of the trials (in order) through run_episode: in this process (local, one
    worker), in `workers` processes, or as Ray tasks. With a journal, the trials it holds are
    taken from it and each new one is appended as it arrives. record = (failed|all, DIR): the
    chosen trials are also written as bags DIR/<object>_<trial> as they arrive. overrides:
    PlannerConfig fields set over the method's preset (`--set`). tolerance: the goal region (m,
    deg) the results are scored at."""
    [(results, _)] = run_methods([FastRun(method, trials, journal, record)], specs, models_dir,
                                 candidates, seed, oracle_candidates, workers, progress, backend,
                                 ray_address, overrides=overrides, tolerance=tolerance)
    return results


def run_methods(runs: list[FastRun], specs: list, models_dir, candidates: int, seed: int,
                oracle_candidates: int, workers: int = 1, progress: bool = True,
                backend: str = 'local', ray_address: str | None = None, on_done=None,
                overrides: dict | None = None, tolerance: tuple = PAPER_REGION,
                heights: bool = False) -> list:
    """(TrialResults in trial order, wall seconds) of every run, all through one pool of workers
    (one start-up; no worker waits for the last trial of a method before the next method starts).
    The trials are queued run after run and runs complete in order: a run's seconds reach from
    the completion of the run before it (or the start) to its own last trial. on_done(index,
    results, seconds) is called as each run completes. heights: give the planner each trial's
    object height (`--tipping`)."""
    outs, jobs = [], []
    for k, run in enumerate(runs):
        journaled = run.journal.load() if run.journal else {}
        outs.append([result_from_json(journaled[trial_key(t)]) if trial_key(t) in journaled else None
                     for t in run.trials])
        jobs += [((k, i), run.method, t, candidates, seed, oracle_candidates, run.record is not None,
                  overrides or {}, heights)
                 for i, t in enumerate(run.trials) if outs[k][i] is None]
    total = sum(len(run.trials) for run in runs)
    desc = runs[0].method if len(runs) == 1 else f'{len(runs)} methods'
    bar = tqdm(total=total, initial=total - len(jobs), desc=f'{desc} ({backend})',
               disable=not progress, file=sys.stderr)
    done: list = []                          # (results, seconds) of the completed runs, in order
    missing = [sum(r is None for r in out) for out in outs]
    last = time.perf_counter()

    def finish_ready() -> None:
        nonlocal last
        while len(done) < len(runs) and missing[len(done)] == 0:
            k, now = len(done), time.perf_counter()
            done.append((with_symmetry(runs[k].trials, outs[k], specs, tolerance), now - last))
            last = now
            if on_done:
                on_done(k, *done[k])

    def collect(results) -> None:
        finish_ready()
        for (k, i), res in results:
            res.record.tolerance = tuple(tolerance)
            _keep(runs[k], runs[k].trials[i], res)
            outs[k][i] = res
            missing[k] -= 1
            bar.update()
            finish_ready()

    if backend == 'local' and workers <= 1:
        _init_worker(str(models_dir), specs)
        try:
            collect(map(_run_in_worker, jobs))
        finally:
            _worker.pop('world').close()
    else:
        collect(parallel.imap_unordered(_run_in_worker, jobs, backend, workers, ray_address,
                                        _init_worker, (str(models_dir), specs)))
    bar.close()
    return done


def with_symmetry(trials: list[TrialSpec], results: list, specs: list,
                  tolerance: tuple = PAPER_REGION) -> list:
    """The results, each record scored modulo its object's symmetry (ObjectSpec.symmetry) at the
    goal region `tolerance` (m, deg)."""
    symmetry = {s.name: s.symmetry for s in specs}
    for t, r in zip(trials, results):
        r.record.symmetry = symmetry[t.object_name]
        r.record.tolerance = tuple(tolerance)
    return results


def _keep(run: FastRun, trial: TrialSpec, res: TrialResult) -> None:
    """A finished trial: its bag when recorded, its journal line."""
    if run.record and should_record(run.record[0], metrics.succeeded(res.record)):
        write_trial_bag(pathlib.Path(run.record[1]) / f'{trial.object_name}_{trial.index:03d}',
                        res.messages)
    res.messages = None
    if run.journal:
        run.journal.append(trial_json(trial, res), dumps)


def ros_planner_params(method: str, candidates: int, seed: int,
                       overrides: dict | None = None) -> tuple[dict, bool]:
    """(planner node parameters, whether the PPE node runs) for a method over the node graph."""
    if method not in ROS_METHODS:
        raise ValueError(f"method '{method}' cannot run --via-ros (only {', '.join(ROS_METHODS)})")
    params = {'planner': METHODS[method].planner, 'candidates': candidates, 'seed': seed,
              'candidate_source': METHODS[method].candidate_source, **(overrides or {})}
    if METHODS[method].pcom_source == 'vcom':
        params['pcom_timeout'] = 0.0        # no PPE node: the planner falls back to the VCOM at once
        params['ppe_start_timeout'] = 0.0
    else:                                   # the PPE's estimate of every frame, however loaded the
        params['pcom_timeout'] = 30.0       # machine: the same inputs as the fast path
        params['ppe_start_timeout'] = 30.0
    return params, METHODS[method].pcom_source != 'vcom'


def run_ros(method: str, trials: list[TrialSpec], specs: list, models_dir, candidates: int,
            seed: int, domain_id: int, progress: bool = True, overrides: dict | None = None,
            hardware: Hardware = Hardware(), tolerance: tuple = PAPER_REGION) -> list:
    """TrialResults of the trials (in order) through the node graph on `hardware`."""
    params, use_ppe = ros_planner_params(method, candidates, seed, overrides)
    out = []
    with RosTrialRunner(specs, domain_id, models_dir, params, use_ppe, hardware=hardware) as runner:
        for t in tqdm(trials, desc=f'{method} ({hardware.label})', disable=not progress,
                      file=sys.stderr):
            out.append(runner.run(t))
    return with_symmetry(trials, out, specs, tolerance)


def trial_json(trial: TrialSpec, result: TrialResult) -> dict:
    """One line of trials.jsonl."""
    r = result.record
    pos, yaw = metrics.pose_errors(r.final, r.target, r.symmetry)
    success = metrics.succeeded(r)
    return {'object': trial.object_name, 'trial': trial.index, 'seed': trial.seed,
            'symmetry': r.symmetry, 'tolerance': list(r.tolerance),
            'initial_frame_pose': list(trial.initial), 'pcom_offset': list(trial.pcom_offset),
            'goal': dataclasses.asdict(result.goal),
            'initial': list(r.initial), 'target': list(r.target), 'final': list(r.final),
            'success': success, 'planner_succeeded': result.planner_succeeded,
            'reason': result.reason, 'planner_cause': result.cause, 'cause': failures.trial_cause(result, success),
            'final_position_error': pos, 'final_orientation_error': yaw,
            'stage1_steps': sum(1 for s in r.steps if s.stage == 1),
            'stage2_steps': metrics.stage2_steps(r),
            'efforts': {k: list(metrics.efforts(r, k)) for k in metrics.READINGS},
            'pcom_error_mm': None if result.pcom_error is None else 1000 * result.pcom_error,
            'final_tilt_deg': result.final_tilt_deg,
            'seconds': result.seconds,
            'steps': [dataclasses.asdict(s) for s in r.steps]}


def display_path(path) -> str:
    """A path as documents show it: relative to the working directory when inside it (no machine paths)."""
    path = pathlib.Path(path).resolve()
    try:
        return str(path.relative_to(pathlib.Path.cwd().resolve()))
    except ValueError:
        return path.name


def models_trained(models_dir) -> bool:
    """Whether all three weight files record training metrics (untrained test weights do not)."""
    try:
        return all(read_info(pathlib.Path(models_dir) / f'{m}.pt').get('metrics')
                   for m in ('cap', 'fde', 'ppe'))
    except WeightsError:
        return False


def summarize(method: str, trials: list[TrialSpec], results: list, args, path: str,
              seconds: float) -> dict:
    """results.json of one method."""
    by_object: dict[str, list] = {}
    for t, r in zip(trials, results):
        by_object.setdefault(t.object_name, []).append(r)

    def summary_of(res: list) -> dict:
        causes = [failures.trial_cause(r, metrics.succeeded(r.record)) for r in res]
        return {**metrics.object_summary([r.record for r in res]),
                'failures': failures.cause_counts(causes)}

    library = args.objects or 'novel'
    region = getattr(args, 'tolerance', PAPER_REGION)
    planner_claims = sum(1 for r in results if r.planner_succeeded)
    return {'method': method, 'description': METHODS[method].description, 'seed': args.seed,
            'path': path, 'definitions': metrics.DEFINITIONS, 'primary_reading': metrics.PRIMARY_READING,
            'library': library if library in LIBRARIES else display_path(library),
            'trials_per_object': max(t.index for t in trials) + 1,
            'candidates': args.candidates, 'planner_overrides': args.overrides,
            'object_heights': getattr(args, 'tipping', False) and path == 'fast',   # the fast path's only
            'oracle_candidates': simulated_per_decision(method, args),
            'models_dir': display_path(args.models_dir), 'models_trained': models_trained(args.models_dir),
            'protocol': {'stage2_max_steps': args.overrides.get('stage2_max_steps', 26),
                         'position_tolerance_m': region[0],
                         'orientation_tolerance_deg': region[1],
                         'judged_on': 'simulator ground truth, yaw modulo the object symmetry'},
            'objects': {name: {'symmetry': res[0].record.symmetry, **summary_of(res)}
                        for name, res in by_object.items()},
            'overall': summary_of(results),
            'planner_claimed_success': planner_claims,
            'wall_time_s': seconds}


def finite(value):
    """value with every NaN or infinity replaced by None (strict JSON)."""
    if isinstance(value, dict):
        return {k: finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def dumps(value, **kwargs) -> str:
    return json.dumps(finite(value), allow_nan=False, **kwargs)


def write_method(out_dir: pathlib.Path, trials: list, results: list, summary: dict) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / 'results.json').write_text(dumps(summary, indent=2))
    with open(out_dir / 'trials.jsonl', 'w') as f:
        for t, r in zip(trials, results):
            f.write(dumps(trial_json(t, r)) + '\n')
    (out_dir / 'results.md').write_text(method_table(summary))


def compare_paths(method: str, trials: list, specs: list, args, out_dir: pathlib.Path) -> dict:
    """The same trials through the fast path and the node graph: agreement of the ground-truth
    outcome and of the object pose after every push the two have in common."""
    fast = run_fast(method, trials, specs, args.models_dir, args.candidates, args.seed,
                    args.oracle_candidates, 1, not args.quiet, overrides=args.overrides,
                    tolerance=args.tolerance)
    ros = run_ros(method, trials, specs, args.models_dir, args.candidates, args.seed,
                  args.domain_id, not args.quiet, args.overrides, tolerance=args.tolerance)
    rows = [{'object': t.object_name, 'trial': t.index,
             'goal_fast': dataclasses.asdict(f.goal), 'goal_ros': dataclasses.asdict(r.goal),
             'success_fast': metrics.succeeded(f.record), 'success_ros': metrics.succeeded(r.record),
             'stage2_steps_fast': metrics.stage2_steps(f.record),
             'stage2_steps_ros': metrics.stage2_steps(r.record),
             'pushes_fast': len(f.record.steps), 'pushes_ros': len(r.record.steps),
             'reason_fast': f.reason, 'reason_ros': r.reason,
             'cause_fast': failures.trial_cause(f, metrics.succeeded(f.record)),
             'cause_ros': failures.trial_cause(r, metrics.succeeded(r.record)),
             **pose_agreement(f.record, r.record)}
            for t, f, r in zip(trials, fast, ros)]
    agree = sum(1 for row in rows if row['success_fast'] == row['success_ros'])
    same_pushes = sum(1 for row in rows if row['pushes_fast'] == row['pushes_ros'])
    pos = [row['max_position_diff'] for row in rows if row['common_pushes']]
    yaw = [row['max_yaw_diff_deg'] for row in rows if row['common_pushes']]
    report = {'method': method, 'seed': args.seed, 'n': len(rows),
              'agreement': agree / len(rows) if rows else float('nan'),
              'same_push_count': same_pushes / len(rows) if rows else float('nan'),
              'max_position_diff': max(pos, default=float('nan')),
              'median_position_diff': float(np.median(pos)) if pos else float('nan'),
              'max_yaw_diff_deg': max(yaw, default=float('nan')),
              'models_trained': models_trained(args.models_dir), 'trials': rows}
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / 'compare.json').write_text(dumps(report, indent=2))
    return report


def pose_agreement(fast, ros) -> dict:
    """Per-push ground-truth poses of two records of one trial: how far apart they get (m, deg)."""
    n = min(len(fast.steps), len(ros.steps))
    pos = [float(np.hypot(*(np.subtract(a.after[:2], b.after[:2])))) for a, b in
           zip(fast.steps[:n], ros.steps[:n])]
    yaw = [abs(math.degrees(wrap_angle(a.after[2] - b.after[2]))) for a, b in
           zip(fast.steps[:n], ros.steps[:n])]
    return {'common_pushes': n, 'max_position_diff': max(pos, default=0.0),
            'max_yaw_diff_deg': max(yaw, default=0.0)}


def simulated_per_decision(method: str, args) -> int | None:
    """The pushes an oracle-model method simulates per stage-2 decision (None for the others)."""
    if not METHODS[method].oracle_model:
        return None
    search = method_config(METHODS[method], overrides=args.overrides).stage2_search
    return candidates_per_decision(search, args.oracle_candidates)


def journal_settings(method: str, trials: list[TrialSpec], args) -> dict:
    """What a journaled trial's result depends on besides its own spec: a resumed run must match."""
    return {'method': method, 'seed': args.seed, 'candidates': args.candidates,
            'planner_overrides': args.overrides, 'tolerance': list(args.tolerance), 'tipping': args.tipping,
            'oracle_candidates': simulated_per_decision(method, args), 'models_dir': display_path(args.models_dir),
            'trials': [list(trial_key(t)) for t in trials]}


def round_robin(trials: list[TrialSpec], n: int) -> list[TrialSpec]:
    """The first n trials taken in turn from each object (trial 0 of every object first)."""
    return sorted(trials, key=lambda t: (t.index, t.object_index))[:n]


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog='evaluate', description=__doc__.splitlines()[0])
    p.add_argument('--objects', default=None,
                   help=f"object YAML, or a library name ({', '.join(LIBRARIES)}; default: novel)")
    p.add_argument('--trials', type=int, default=100, help='trials per object')
    p.add_argument('--seed', type=int, default=0, help='base seed of the trials and the planner')
    p.add_argument('--workers', type=int, default=1, help='processes for the fast path')
    p.add_argument('--backend', choices=parallel.BACKENDS, default='local',
                   help='fast path on local processes or on Ray tasks (make setup-ray)')
    p.add_argument('--ray-address', default=None,
                   help="Ray cluster to join ('auto', 'ray://HOST:10001'); default: start a local "
                        'Ray instance with --workers CPUs')
    p.add_argument('--out', default=None, help='output folder (default out/eval/<method>, '
                                               'or out/eval for --method all)')
    p.add_argument('--method', default='full',
                   help=f"a method, several separated by commas (one worker pool for all), or all: "
                        f"{', '.join(METHODS)}")
    p.add_argument('--oracle-trials', type=int, default=None,
                   help='trials per object of the oracle-model methods: the first N of the same '
                        'trials (default: --trials)')
    p.add_argument('--models-dir', default=None, help='cap.pt, fde.pt, ppe.pt (default: '
                                                      '$PUSH_MODELS_DIR or <repo>/models)')
    p.add_argument('--candidates', type=int, default=500, help='stage-2 candidates per decision')
    p.add_argument('--oracle-candidates', type=int, default=None,
                   help="oracle-model: pushes simulated per stage-2 decision (the planner's own "
                        'best-ranked candidates; default: ' +
                        ', '.join(f'{n} for {k}' for k, n in DEFAULT_CANDIDATES.items()) + ')')
    p.add_argument('--set', action='append', default=[], metavar='FIELD=VALUE', dest='set',
                   help="a planner config field over every method's preset, e.g. "
                        "--set lookahead_uniform_roots=0 (ablations; repeatable)")
    p.add_argument('--position-tolerance', type=float, default=metrics.POSITION_TOLERANCE, metavar='M',
                   help='goal region: position (m; default the paper\'s 0.05); planned for, with the '
                        'stop margin and look-ahead target that go with it, and scored at')
    p.add_argument('--orientation-tolerance', type=float, default=metrics.ORIENTATION_TOLERANCE_DEG,
                   metavar='DEG', help="goal region: orientation (deg; default the paper's 10), as above")
    p.add_argument('--tipping', action=argparse.BooleanOptionalAction, default=True,
                   help="fast path: give the planner each object's height (its object_height, what the "
                        'RGB-D camera measures), so that it never chooses a push that would tip the '
                        'object over (planning/tipping.py; default); --no-tipping: heights unknown, no check')
    p.add_argument('--via-ros', action='store_true', help='run the trials through the node graph')
    p.add_argument('--robot', choices=('sim', 'ur'), default='sim',
                   help="--via-ros: sim (the sim executes the pushes) or ur (push_ur drives the sim "
                        "playing ur_robot_driver, in arm mode)")
    p.add_argument('--camera', choices=('mask', 'rgbd'), default='mask',
                   help="--via-ros --robot ur: mask (the sim's masks) or rgbd (rgbd_mask on the sim's "
                        'colour and depth, calibrated from its board first)')
    p.add_argument('--sim-mode', choices=('fast', 'arm'), default='fast',
                   help="--via-ros --robot sim: the sim's physics (arm: the UR10 under joint control)")
    p.add_argument('--compare-paths', type=int, default=0, metavar='N',
                   help='run N trials through both paths and report their agreement')
    p.add_argument('--domain-id', type=int, default=DEFAULT_DOMAIN_ID,
                   help='ROS_DOMAIN_ID of the node graph (--via-ros, --compare-paths)')
    p.add_argument('--record', nargs=2, metavar=('failed|all', 'DIR'), default=None,
                   help='fast path: write the failed (or all) trials as bags DIR/<method>/'
                        '<object>_<trial>, to open in Foxglove or render_bag')
    p.add_argument('--quiet', action='store_true', help='no progress bar')
    args = parse_strict(p, argv)
    args.methods = list(METHODS) if args.method == 'all' else args.method.split(',')
    unknown = [m for m in args.methods if m not in METHODS]
    if unknown or len(set(args.methods)) < len(args.methods):
        p.error(f"--method: {', '.join(unknown) or 'a method named twice'} (choose from "
                f"{', '.join(METHODS)}, or all)")
    args.oracle_trials = args.trials if args.oracle_trials is None else args.oracle_trials
    if min(args.trials, args.oracle_trials, args.workers, args.candidates,
           1 if args.oracle_candidates is None else args.oracle_candidates) < 1:
        p.error('--trials, --oracle-trials, --oracle-candidates, --workers and --candidates must be '
                'positive')
    if parallel.unavailable(args.backend):
        p.error(parallel.unavailable(args.backend))
    if args.record and args.record[0] not in RECORD_MODES:
        p.error(f"--record takes failed or all, then a folder (got '{args.record[0]}')")
    if (args.robot, args.camera, args.sim_mode) != ('sim', 'mask', 'fast') and not args.via_ros:
        p.error('--robot, --camera and --sim-mode choose the node graph of --via-ros')
    try:
        args.hardware = Hardware(args.robot, args.camera, 'arm' if args.robot == 'ur' else args.sim_mode)
    except ValueError as err:
        p.error(str(err))
    if args.record and args.via_ros:
        p.error('--record records fast-path trials; for the node graph use `ros2 run push_planner record`')
    try:
        args.overrides = parse_overrides(args.set)
        for m in args.methods:
            preset_config(METHODS[m].planner, **args.overrides)
    except ValueError as err:
        p.error(f'--set: {err}')
    try:
        args.tolerance, args.overrides = region_overrides(args.methods, args.overrides,
                                                          args.position_tolerance, args.orientation_tolerance)
    except ValueError as err:
        p.error(str(err))
    args.models_dir = pathlib.Path(args.models_dir or default_models_dir())
    return args


def region_overrides(methods: list, overrides: dict, position_tolerance: float,
                     orientation_tolerance_deg: float) -> tuple[tuple, dict]:
    """((m, deg) the trials are scored at, the planner overrides that plan for that region): the
    `--set` overrides plus the fields planning.tolerances sets where they differ from the preset's
    (none at the paper's region). ValueError for a bad region, one that `--set` also sets, or
    methods whose presets would need different fields."""
    if {'position_tolerance', 'orientation_tolerance_deg'} & set(overrides):
        raise ValueError('the goal region is set by --position-tolerance and --orientation-tolerance, '
                         'not --set')
    changes = []
    for m in methods:
        config = preset_config(METHODS[m].planner, **overrides)
        changes.append({k: v for k, v in tolerance_overrides(config, position_tolerance,
                                                             orientation_tolerance_deg).items()
                        if v != getattr(config, k)})
    if any(c != changes[0] for c in changes):
        raise ValueError('--position-tolerance, --orientation-tolerance: the methods\' presets need '
                         'different margins; evaluate them one at a time')
    return (float(position_tolerance), float(orientation_tolerance_deg)), {**overrides, **changes[0]}


def main(argv=None) -> int:
    args = parse_args(argv)
    torch.set_num_threads(1)
    objects = args.objects or 'novel'
    specs = load_objects(library_path(objects) if objects in LIBRARIES else objects)
    try:
        Models.load(args.models_dir)
    except WeightsError as err:
        print(f'evaluate: {err}', file=sys.stderr)
        return 1
    trials = make_trials(specs, args.trials, args.seed)
    oracle_trials = make_trials(specs, args.oracle_trials, args.seed)
    trials_of = {m: oracle_trials if METHODS[m].oracle_model else trials for m in METHODS}
    methods = args.methods
    if args.via_ros or args.compare_paths:
        if not any(m in ROS_METHODS for m in methods):
            print(f"evaluate: method '{args.method}' cannot run through the node graph "
                  f"(only {', '.join(ROS_METHODS)})", file=sys.stderr)
            return 1
        methods = [m for m in methods if m in ROS_METHODS]
    base = pathlib.Path(args.out or 'out/eval')
    out_of = (lambda m: base / m) if (len(args.methods) > 1 or args.out is None) else (lambda m: base)
    if args.compare_paths:
        for m in methods:
            report = compare_paths(m, round_robin(trials, args.compare_paths), specs, args, out_of(m))
            print(f"{m}: fast and ROS paths agree on {report['agreement'] * 100:.0f} % of "
                  f"{report['n']} trials -> {out_of(m) / 'compare.json'}")
        return 0
    all_results = {}

    def finish(m: str, results: list, path: str, seconds: float) -> None:
        summary = summarize(m, trials_of[m], results, args, path, seconds)
        write_method(out_of(m), trials_of[m], results, summary)
        all_results[m] = summary
        print(f"{m}: acc {summary['overall']['acc']:.2f}, rotation effort "
              f"{summary['overall']['rotation_effort']['mean']:.2f} steps/10 deg, translation effort "
              f"{summary['overall']['translation_effort']['mean']:.2f} steps/cm "
              f"({summary['wall_time_s']:.0f} s) -> {out_of(m)}", flush=True)

    if args.via_ros:
        for m in methods:
            t0 = time.perf_counter()
            results = run_ros(m, trials, specs, args.models_dir, args.candidates, args.seed,
                              args.domain_id, not args.quiet, args.overrides, args.hardware,
                              args.tolerance)
            finish(m, results, args.hardware.label, time.perf_counter() - t0)
    else:
        runs = [FastRun(m, trials_of[m], TrialJournal(out_of(m), journal_settings(m, trials_of[m], args)),
                        (args.record[0], str(pathlib.Path(args.record[1]) / m)) if args.record else None)
                for m in methods]

        def done(k: int, results: list, seconds: float) -> None:
            finish(runs[k].method, results, 'fast', seconds)
            runs[k].journal.remove()

        run_methods(runs, specs, args.models_dir, args.candidates, args.seed, args.oracle_candidates,
                    args.workers, not args.quiet, args.backend, args.ray_address, done, args.overrides,
                    args.tolerance, args.tipping)
    if len(methods) > 1:
        base.mkdir(parents=True, exist_ok=True)
        (base / 'summary.json').write_text(dumps(all_results, indent=2))
        (base / 'summary.md').write_text(summary_table(all_results))
    return 0


if __name__ == '__main__':
    sys.exit(main())
