"""The evaluated methods and the in-process trial runner (`run_episode`, no DDS).

Every method runs through the same harness, on the same trials, with one of the two planners of
`planning.presets` (`paper`: the seed paper's method; `full`: this project's planner):
- `paper` / `full`: stage-2 candidates from CAP, scored by FDE, PCOM from the PPE;
- `paper-random` / `random`: stage-2 candidates uniform in the action space, same FDE, same count;
- `paper-no-ppe` / `no-ppe`: the PCOM taken as the VCOM (no PPE; `full`'s PCOM fit still refines it
  from the pushes, with the VCOM as its prior);
- `paper-oracle-pcom` / `oracle-pcom`: the simulator's true PCOM in place of the PPE's estimate,
  planned with as it is (`full`'s PCOM fit off);
- `paper-oracle-model` / `oracle-model`: the simulator as the stage-2 forward model
  (oracle_model.py), PCOM from the PPE: the ceiling of better learned models;
- `oracle-stage1` (`full` only; the paper's stage 1 has no choice to make): the simulator's true
  change of each of stage 1's lines in place of the FDE's, stage 2 unchanged: what stage 1's
  choice loses to the FDE's error. As with `oracle-model`, the chosen push's prediction (read by
  the yaw tracker and the push memory) is then the true change.
"""
from __future__ import annotations

import pathlib
from dataclasses import dataclass

import numpy as np

from push_perception.geometry import CameraModel
from push_planner.models.cap import load_cap
from push_planner.evaluation.episode import run_episode
from push_planner.models.fde import load_fde
from push_planner.evaluation.metrics import StepRecord, TrialRecord
from push_planner.evaluation.oracle_model import OracleModelPlanner, OracleStage1Planner
from push_planner.models.ppe import PpeTracker, load_ppe
from push_planner.evaluation.trials import TrialResult, TrialSpec, centroid_pose, planner_goal
from push_planner.planning.presets import preset_config
from push_planner.planning.two_stage import TwoStagePlanner


@dataclass(frozen=True)
class Method:
    name: str
    planner: str                 # planning.presets name: 'paper' or 'full'
    candidate_source: str        # stage2 source: 'cap' or 'uniform'
    pcom_source: str             # run_episode pcom_source: 'ppe', 'vcom' or 'oracle'
    oracle_model: bool
    description: str
    oracle_stage1: bool = False


_VARIANTS = (('', 'cap', 'ppe', False, 'CAP/FDE, PCOM from PPE'),
             ('random', 'uniform', 'ppe', False, 'uniform stage-2 candidates, FDE, PCOM from PPE'),
             ('no-ppe', 'cap', 'vcom', False, 'CAP/FDE, PCOM = VCOM'),
             ('oracle-pcom', 'cap', 'oracle', False, 'CAP/FDE, true PCOM'),
             ('oracle-model', 'cap', 'ppe', True, 'CAP, simulator as forward model, PPE'))
_PLANNERS = {'paper': "the paper's 2-stage method", 'full': 'the full planner'}


def _method_name(planner: str, variant: str) -> str:
    if planner == 'full':
        return variant or 'full'
    return f'paper-{variant}' if variant else 'paper'


METHODS = {m.name: m for m in (
    Method(_method_name(p, v), p, src, pcom, oracle, f'{_PLANNERS[p]}: {desc}')
    for p in _PLANNERS for v, src, pcom, oracle, desc in _VARIANTS)}
METHODS['oracle-stage1'] = Method('oracle-stage1', 'full', 'cap', 'ppe', False,
                                  f"{_PLANNERS['full']}: simulator as stage 1's forward model, CAP/FDE, PPE",
                                  oracle_stage1=True)


@dataclass
class Models:
    cap: object
    fde: object
    ppe: object

    @classmethod
    def load(cls, models_dir) -> 'Models':
        """cap.pt, fde.pt and ppe.pt (+ .json) from models_dir; WeightsError names what is wrong."""
        d = pathlib.Path(models_dir)
        return cls(load_cap(d / 'cap.pt'), load_fde(d / 'fde.pt'), load_ppe(d / 'ppe.pt'))


def method_config(method: Method, candidates: int = 500, planner_seed: int = 0,
                  overrides: dict | None = None):
    """The PlannerConfig a method runs: its planner's preset, the overrides, its candidate source;
    with the true PCOM, no PCOM fit (the oracle is planned with as it is)."""
    return preset_config(method.planner, **{'candidates': candidates, **(overrides or {}),
                                            'candidate_source': method.candidate_source,
                                            'seed': planner_seed,
                                            **({'pcom_fit': False} if method.pcom_source == 'oracle' else {})})


def fast_episode(world, models: Models, method: Method, trial: TrialSpec, spec,
                 candidates: int = 500, planner_seed: int = 0, oracle_candidates: int | None = None,
                 keep_masks: bool = False, overrides: dict | None = None):
    """(EpisodeLog, goal, initial centroid pose, camera) of one trial run in `world` (a PushWorld)
    with run_episode. overrides: PlannerConfig fields over the method's preset."""
    world.reset(spec, trial.initial, np.asarray(trial.pcom_offset))
    camera = CameraModel.from_dict(world.camera_info())
    initial = centroid_pose(spec, world.object_pose())
    goal = planner_goal(trial, initial[2])
    config = method_config(method, candidates, planner_seed, overrides)
    if method.oracle_model:
        planner = OracleModelPlanner(models.cap, models.fde, camera, config, world, oracle_candidates)
    elif method.oracle_stage1:
        planner = OracleStage1Planner(models.cap, models.fde, camera, config, world)
    else:
        planner = TwoStagePlanner(models.cap, models.fde, camera, config)
    tracker = PpeTracker(models.ppe) if method.pcom_source == 'ppe' else None
    log = run_episode(world, planner, tracker, goal, method.pcom_source, keep_masks=keep_masks)
    return log, goal, initial, camera


def run_fast_trial(world, models: Models, method: Method, trial: TrialSpec, spec,
                   candidates: int = 500, planner_seed: int = 0,
                   oracle_candidates: int | None = None, record: bool = False,
                   overrides: dict | None = None) -> TrialResult:
    """One trial in `world` (a PushWorld) with run_episode; poses from the world's ground truth.
    record: also return the episode as messages (trial_bag.episode_messages). overrides:
    PlannerConfig fields over the method's preset."""
    log, goal, initial, camera = fast_episode(world, models, method, trial, spec, candidates, planner_seed,
                                              oracle_candidates, record, overrides)
    steps = [StepRecord(s.stage, centroid_pose(spec, s.pose), centroid_pose(spec, s.pose_after),
                        s.planning_time) for s in log.steps if s.push_ok]
    trial_record = TrialRecord(initial, trial.target, centroid_pose(spec, log.final_pose), steps)
    pcom_error = (float(np.mean([np.linalg.norm(s.planned_pcom - s.true_pcom) for s in log.steps]))
                  if method.pcom_source == 'ppe' else None)
    messages = None
    if record:
        from push_planner.evaluation.trial_bag import episode_messages   # rclpy only when asked
        messages = episode_messages(log, world.camera_info(), camera)
    return TrialResult(trial_record, goal, log.succeeded, log.reason, log.seconds, pcom_error,
                       messages, log.cause)
