"""One pushing episode without DDS: the planner and PPE driving a `push_sim.world.PushWorld`.

`run_episode` uses the same planner (`TwoStagePlanner`) and PPE update (`update_tracker`) as the
nodes, so the evaluator measures what the node graph does. Also here: `Frame` (a mask with its
state) and `FrameBuffer`, which the nodes use to pair masks and object states by stamp.
"""
from __future__ import annotations

import collections
import math
import time
from dataclasses import dataclass, field

import numpy as np

from push_perception.geometry import CameraModel, MaskState, first_contacts, mask_state, table_crop
from push_planner.goal import Goal, validate_goal
from push_planner.stage2 import CROP_RESOLUTION, CROP_SIZE
from push_planner.two_stage import OUTCOME_FAILED, OUTCOME_NONE, OUTCOME_SUCCEEDED, TwoStagePlanner

PCOM_SOURCES = ('ppe', 'vcom', 'oracle')


@dataclass
class Frame:
    """One observation: the mask and what perception says about it."""

    mask: np.ndarray
    state: MaskState
    stamp: int = 0             # nanoseconds (the mask's header stamp in the nodes)


class FrameBuffer:
    """The last `size` masks and object states, paired by stamp (nanoseconds), in arrival order."""

    def __init__(self, size: int = 16):
        self._masks: collections.OrderedDict[int, np.ndarray] = collections.OrderedDict()
        self._states: collections.OrderedDict[int, MaskState] = collections.OrderedDict()
        self._arrival: dict[int, int] = {}
        self._count = 0
        self._size = size

    @property
    def count(self) -> int:
        """How many masks have arrived so far (a position in arrival order)."""
        return self._count

    def _put(self, table, stamp: int, value) -> None:
        table[stamp] = value
        table.move_to_end(stamp)
        while len(table) > self._size:
            table.popitem(last=False)

    def add_mask(self, stamp: int, mask: np.ndarray) -> None:
        if stamp not in self._masks:
            self._count += 1
            self._arrival[stamp] = self._count
        self._put(self._masks, stamp, mask)
        self._arrival = {s: a for s, a in self._arrival.items() if s in self._masks}

    def add_state(self, stamp: int, state: MaskState) -> None:
        self._put(self._states, stamp, state)

    def get(self, stamp: int) -> Frame | None:
        """The frame of that stamp once both its mask and its state have arrived."""
        if stamp in self._masks and stamp in self._states:
            return Frame(self._masks[stamp], self._states[stamp], stamp)
        return None

    def latest(self) -> Frame | None:
        """The newest complete frame."""
        for stamp in reversed(self._masks):
            frame = self.get(stamp)
            if frame is not None:
                return frame
        return None

    def latest_before(self, stamp: int) -> Frame | None:
        """The newest complete frame stamped before `stamp`."""
        for s in sorted(self._masks, reverse=True):
            if s < stamp and s in self._states:
                return self.get(s)
        return None

    def first_after(self, count: int) -> Frame | None:
        """The oldest complete frame whose mask arrived after arrival position `count`."""
        for stamp in self._masks:
            if self._arrival[stamp] > count and stamp in self._states:
                return self.get(stamp)
        return None


def update_tracker(tracker, camera: CameraModel, before: Frame, after: Frame, start, end) -> np.ndarray:
    """Feeds one executed push to a PpeTracker; returns its PCOM estimate after the push.

    Both crops are centred at the VCOM before the push; the contact is the push's first contact
    with the contour before it (the pusher centre's end point when the segment misses).
    """
    vcom = before.state.vcom
    start, end = np.asarray(start, float), np.asarray(end, float)
    c = first_contacts(before.state.contour, before.state.normals, start[None], end[None])
    if c.touch[0]:
        contact, normal = c.point[0], c.normal[0]
    else:
        contact, normal = end, np.zeros(2)
    crop = table_crop(before.mask, camera, vcom, CROP_SIZE, CROP_RESOLUTION) > 0
    crop_next = table_crop(after.mask, camera, vcom, CROP_SIZE, CROP_RESOLUTION) > 0
    return tracker.update(crop, crop_next, np.concatenate([start, end]), vcom, after.state.vcom,
                          contact, normal)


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
    """Pushes the object in `world` toward `goal` until the planner ends the episode.

    tracker: a PpeTracker (or None: then the PCOM estimate is the VCOM). pcom_source: what the
    planner is given as PCOM: 'ppe' (the tracker's estimate), 'vcom', or 'oracle' (the world's
    true PCOM). max_steps: a safety cap on pushes (default: both stage limits + 1).
    """
    if pcom_source not in PCOM_SOURCES:
        raise ValueError(f'pcom_source must be one of {PCOM_SOURCES}, got {pcom_source!r}')
    if pcom_source == 'ppe' and tracker is None:
        raise ValueError("pcom_source 'ppe' needs a tracker")
    cfg = planner.config
    max_steps = cfg.stage1_max_steps + cfg.stage2_max_steps + 1 if max_steps is None else max_steps
    camera = planner.camera
    t_start = time.perf_counter()
    log = EpisodeLog(goal, pcom_source, np.asarray(world.object_pose(), float))
    reason = validate_goal(goal.x, goal.y, goal.yaw)
    mask = world.render_mask()
    frame = Frame(mask, mask_state(mask, camera))
    if not reason:
        try:
            planner.start(goal, frame.mask, frame.state)
        except ValueError as err:
            reason = str(err)
    if reason:
        return _finish(log, world, OUTCOME_FAILED, reason, t_start)
    log.goal_mask = planner.goal_mask
    if tracker is not None:
        tracker.reset()
    estimate = np.asarray(frame.state.vcom, float)
    while True:
        pcom = {'ppe': estimate, 'vcom': frame.state.vcom, 'oracle': world.true_pcom()}[pcom_source]
        d = planner.decide(frame.mask, frame.state, pcom)
        step = StepLog(d.stage, d.step, np.asarray(frame.state.vcom, float), frame.state.area,
                       np.asarray(pcom, float), estimate.copy(), np.asarray(world.true_pcom(), float),
                       np.asarray(world.object_pose(), float), d.position_error,
                       d.orientation_error, d.dyaw, d.ambiguous, d.planning_time, d.reason,
                       d.start, d.end, d.subgoal, d.predicted,
                       mask=frame.mask if keep_masks else None)
        log.steps.append(step)
        if d.done:
            log.final_position_error, log.final_orientation_error = d.position_error, d.orientation_error
            return _finish(log, world, d.outcome, d.reason, t_start)
        if log.pushes() >= max_steps:
            return _finish(log, world, OUTCOME_FAILED, f'episode step cap {max_steps} reached', t_start)
        outcome = world.push(d.start, d.end)
        step.push_ok, step.contact_made = bool(outcome.ok), bool(outcome.contact_made)
        step.pose_after = np.asarray(outcome.pose_after, float)
        if not outcome.ok:
            planner.stop()
            return _finish(log, world, OUTCOME_FAILED, f'push rejected: {outcome.reason}', t_start)
        mask = world.render_mask()
        after = Frame(mask, mask_state(mask, camera))
        if not after.state.valid:
            planner.stop()
            return _finish(log, world, OUTCOME_FAILED, f'lost the object: {after.state.reason}', t_start)
        if tracker is not None:
            t0 = time.perf_counter()
            estimate = update_tracker(tracker, camera, frame, after, d.start, d.end)
            step.ppe_time = time.perf_counter() - t0
        else:
            estimate = np.asarray(after.state.vcom, float)
        frame = after


def _finish(log: EpisodeLog, world, outcome: int, reason: str, t_start: float) -> EpisodeLog:
    log.outcome, log.reason = outcome, reason
    log.final_pose = np.asarray(world.object_pose(), float)
    log.seconds = time.perf_counter() - t_start
    if log.steps and math.isnan(log.final_position_error):
        last = log.steps[-1]
        log.final_position_error, log.final_orientation_error = last.position_error, last.orientation_error
    return log
