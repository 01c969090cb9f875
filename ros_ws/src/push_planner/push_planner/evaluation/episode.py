"""One pushing episode in process, on a `push_sim.world.PushWorld`, with ground truth at every step.

`run_episode` runs the planner node's own loop (`planning.episode_loop`) with a `WorldDriver`
and records, beside each decision, the world's true pose and PCOM (`StepLog`, `EpisodeLog`).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from push_planner.evaluation.world_driver import OraclePcom, WorldDriver
from push_planner.planning import episode_loop
from push_planner.planning.causes import CAUSE_NONE
from push_planner.planning.goal import Goal
from push_planner.planning.pcom_sources import TrackerPcom, VcomPcom
from push_planner.planning.two_stage import OUTCOME_NONE, OUTCOME_SUCCEEDED, TwoStagePlanner

PCOM_SOURCES = ('ppe', 'vcom', 'oracle')


@dataclass
class StepLog:
    """One decision of an episode and, unless it ended the episode, the push that followed."""

    stage: int
    step: int
    vcom: np.ndarray                   # VCOM of the mask the decision looked at
    area: float
    pcom: np.ndarray                   # PCOM the planner was given
    pcom_estimate: np.ndarray          # the PPE's estimate (VCOM when there is no tracker)
    true_pcom: np.ndarray
    pose: np.ndarray                   # true object pose before the push (x, y, yaw)
    position_error: float
    orientation_error: float
    dyaw: float
    ambiguous: bool
    planning_time: float               # s in TwoStagePlanner.decide
    reason: str
    start: np.ndarray | None = None
    end: np.ndarray | None = None
    subgoal: np.ndarray | None = None
    predicted: np.ndarray | None = None
    pose_after: np.ndarray | None = None
    push_ok: bool = False
    contact_made: bool = False
    ppe_time: float = 0.0              # s in update_tracker after the push
    mask: np.ndarray | None = None     # the mask, when run_episode(keep_masks=True)
    planned_pcom: np.ndarray | None = None   # the PCOM the decision planned with (Decision.pcom:
                                             # the full planner's PCOM fit, else `pcom`)
    pcom_std: float = float('nan')           # the fit's reported spread of it (Decision.pcom_std)


@dataclass
class EpisodeLog:
    """Everything about one episode; `steps[-1]` is the final decision."""

    goal: Goal
    pcom_source: str
    initial_pose: np.ndarray
    goal_mask: np.ndarray | None = None
    steps: list[StepLog] = field(default_factory=list)
    outcome: int = OUTCOME_NONE
    reason: str = ''
    cause: int = CAUSE_NONE                # causes.CAUSE_*: why it ended, as the planner says
    final_pose: np.ndarray | None = None
    final_position_error: float = float('nan')
    final_orientation_error: float = float('nan')
    seconds: float = 0.0

    @property
    def succeeded(self) -> bool:
        return self.outcome == OUTCOME_SUCCEEDED

    def pushes(self, stage: int | None = None) -> int:
        """Executed pushes, in one stage or in all."""
        return sum(1 for s in self.steps if s.push_ok and (stage is None or s.stage == stage))


def run_episode(world, planner: TwoStagePlanner, tracker, goal: Goal, pcom_source: str = 'ppe',
                max_steps: int | None = None, keep_masks: bool = False) -> EpisodeLog:
    """Pushes the object in `world` toward `goal` until the episode ends.

    tracker: a PpeTracker (or None). pcom_source: what the planner is given as PCOM: 'ppe' (the
    tracker's estimate), 'vcom', or 'oracle' (the world's true PCOM). max_steps: a safety cap on
    pushes (default: both stage limits + 1).
    """
    if pcom_source not in PCOM_SOURCES:
        raise ValueError(f'pcom_source must be one of {PCOM_SOURCES}, got {pcom_source!r}')
    if pcom_source == 'ppe' and tracker is None:
        raise ValueError("pcom_source 'ppe' needs a tracker")
    camera = planner.camera
    source = {'ppe': lambda: TrackerPcom(tracker, camera), 'vcom': VcomPcom,
              'oracle': lambda: OraclePcom(world)}[pcom_source]()
    t_start = time.perf_counter()
    log = EpisodeLog(goal, pcom_source, np.asarray(world.object_pose(), float))
    driver = WorldDriver(world, camera)
    recorder = _Recorder(world, log, pcom_source == 'ppe', keep_masks)
    result = episode_loop.run_episode(driver, planner, source, goal, driver.frame(), recorder, max_steps)
    log.outcome, log.reason, log.cause = result.outcome, result.reason, result.cause
    log.final_position_error, log.final_orientation_error = result.final_errors
    log.final_pose = np.asarray(world.object_pose(), float)
    log.seconds = time.perf_counter() - t_start
    return log


class _Recorder(episode_loop.EpisodeListener):
    """Builds the EpisodeLog's StepLogs, with the world's ground truth."""

    def __init__(self, world, log: EpisodeLog, pcom_is_estimate: bool, keep_masks: bool):
        self.world, self.log = world, log
        self.pcom_is_estimate, self.keep_masks = pcom_is_estimate, keep_masks

    def on_start(self, planner, frame) -> None:
        self.log.goal_mask = planner.goal_mask

    def on_decision(self, d, frame, pcom) -> None:
        vcom = np.asarray(frame.state.vcom, float)
        self.log.steps.append(StepLog(
            d.stage, d.step, vcom, frame.state.area, np.asarray(pcom, float),
            np.asarray(pcom, float) if self.pcom_is_estimate else vcom.copy(),
            np.asarray(self.world.true_pcom(), float), np.asarray(self.world.object_pose(), float),
            d.position_error, d.orientation_error, d.dyaw, d.ambiguous, d.planning_time, d.reason,
            d.start, d.end, d.subgoal, d.predicted, mask=frame.mask if self.keep_masks else None,
            planned_pcom=np.asarray(pcom if d.pcom is None else d.pcom, float), pcom_std=d.pcom_std))

    def on_push(self, d, report, pcom_seconds: float) -> None:
        step = self.log.steps[-1]
        step.push_ok, step.contact_made = bool(report.executed), bool(report.contact)
        step.pose_after = np.asarray(self.world.object_pose(), float)
        step.ppe_time = pcom_seconds
