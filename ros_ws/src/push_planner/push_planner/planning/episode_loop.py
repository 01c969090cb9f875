"""The one pushing loop. The planner node runs it over DDS, the evaluator in process over a PushWorld.

A `Driver` executes a push and returns the first frame after it (or why the episode must end); a
`PcomSource` gives the PCOM the planner is told (the PPE's estimate, the VCOM, or ground truth);
an `EpisodeListener` hears every decision and push (the node publishes statuses from it, the
evaluator records ground truth). `run_episode` starts the planner on the first frame, then
decides, pushes and updates the PCOM until the planner ends the episode, the driver reports a
problem, the object leaves the mask, or `max_steps` pushes were made. Each end carries its cause
(`causes.CAUSE_*`): the planner's, the driver's for its problem, or the loop's own.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from push_planner.planning.causes import (CAUSE_GOAL_REFUSED, CAUSE_NONE, CAUSE_OTHER, CAUSE_OUT_OF_VIEW,
                                          CAUSE_STEP_LIMIT)
from push_planner.planning.frames import Frame
from push_planner.planning.goal import Goal, validate_goal
from push_planner.planning.two_stage import (OUTCOME_FAILED, OUTCOME_REJECTED, Decision,
                                             TwoStagePlanner)


@dataclass
class PushReport:
    """What a driver says about one push."""

    executed: bool               # the pusher moved: the push counts, whatever came after
    frame: Frame | None = None   # the first frame after the push settled (None on a problem)
    problem: str = ''            # why the episode must end ('' = go on)
    contact: bool = False        # the pusher touched the object (where the driver knows)
    cause: int = CAUSE_NONE      # with a problem: causes.CAUSE_* (CAUSE_OTHER if the driver says none)


class Driver(Protocol):
    def push(self, start: np.ndarray, end: np.ndarray) -> PushReport:
        """Executes one push (table frame, m) and waits for the frame after it."""

    def stop(self) -> None:
        """The episode has ended (the driver may release the arm, stop waiting, ...)."""


class PcomSource(Protocol):
    def reset(self, frame: Frame) -> np.ndarray:
        """The PCOM for the first decision of an episode starting at `frame`."""

    def update(self, before: Frame, after: Frame, start, end) -> np.ndarray:
        """The PCOM after the push (start, end) took `before` to `after`."""


class EpisodeListener:
    """Hooks of run_episode; the default does nothing."""

    def on_start(self, planner: TwoStagePlanner, frame: Frame) -> None:
        """The planner has started on `frame` (its goal mask is set)."""

    def on_decision(self, decision: Decision, frame: Frame, pcom: np.ndarray) -> None:
        """A decision was made on `frame` with `pcom`; a push follows unless decision.done."""

    def on_push(self, decision: Decision, report: PushReport, pcom_seconds: float) -> None:
        """The push of `decision` went as `report` says (pcom_seconds: time in PcomSource.update)."""


@dataclass
class EpisodeResult:
    outcome: int                 # two_stage.OUTCOME_*
    reason: str
    cause: int = CAUSE_NONE      # causes.CAUSE_*: why it ended, unless it succeeded
    pushes: int = 0              # executed pushes, both stages
    decisions: list[Decision] = field(default_factory=list)
    last_frame: Frame | None = None

    @property
    def final_errors(self) -> tuple[float, float]:
        """(position m, |orientation| rad) as the planner saw them at its last decision."""
        if not self.decisions:
            return float('nan'), float('nan')
        d = self.decisions[-1]
        return d.position_error, d.orientation_error


def run_episode(driver: Driver, planner: TwoStagePlanner, pcom_source: PcomSource, goal: Goal,
                frame: Frame, listener: EpisodeListener | None = None,
                max_steps: int | None = None) -> EpisodeResult:
    """Pushes toward `goal` from `frame` until the episode ends; see the module docstring."""
    listener = listener or EpisodeListener()
    cfg = planner.config
    max_steps = cfg.stage1_max_steps + cfg.stage2_max_steps + 1 if max_steps is None else max_steps
    reason = validate_goal(goal.x, goal.y, goal.yaw)
    if not reason:
        try:
            planner.start(goal, frame.mask, frame.state)
        except ValueError as err:
            reason = str(err)
    if reason:
        return EpisodeResult(OUTCOME_REJECTED, reason, CAUSE_GOAL_REFUSED, last_frame=frame)
    listener.on_start(planner, frame)
    result = EpisodeResult(OUTCOME_FAILED, '', CAUSE_OTHER, last_frame=frame)
    pcom = np.asarray(pcom_source.reset(frame), float)
    try:
        while True:
            d = planner.decide(frame.mask, frame.state, pcom)
            result.decisions.append(d)
            listener.on_decision(d, frame, pcom)
            if d.done:
                result.outcome, result.reason, result.cause = d.outcome, d.reason, d.cause
                return result
            if result.pushes >= max_steps:
                result.reason, result.cause = f'episode step cap {max_steps} reached', CAUSE_STEP_LIMIT
                return result
            report = driver.push(d.start, d.end)
            result.pushes += int(report.executed)
            if not report.problem and not report.frame.state.valid:
                report.problem, report.cause = f'lost the object: {report.frame.state.reason}', CAUSE_OUT_OF_VIEW
            if report.problem:
                listener.on_push(d, report, 0.0)
                result.reason, result.cause = report.problem, report.cause or CAUSE_OTHER
                return result
            t0 = time.perf_counter()
            pcom = np.asarray(pcom_source.update(frame, report.frame, d.start, d.end), float)
            listener.on_push(d, report, time.perf_counter() - t0)
            frame = result.last_frame = report.frame
    finally:
        planner.stop()
        driver.stop()
