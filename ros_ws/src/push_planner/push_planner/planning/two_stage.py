"""The hybrid 2-stage planner (docs/ARCHITECTURE.md, "Where each concept of the paper lives"): greedy translation, then CAP + FDE pushes.

`TwoStagePlanner.start(goal, mask)` fixes the goal mask; each `decide(mask, state, pcom)` looks at
the current mask and returns the next push or the end of the episode. Stage 1 runs until the
position error is within `stage1_tolerance` (or `stage1_max_steps` pushes); stage 2 runs at most
`stage2_max_steps` pushes. Success is judged at every decision on the goal region
(`position_tolerance`, `orientation_tolerance_deg`). Stage and outcome numbers are those of
push_msgs/PlannerStatus.
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np
import torch

from push_perception.contract import ORIENTATION_TOLERANCE_DEG, POSITION_TOLERANCE
from push_perception.geometry import CameraModel, MaskState, first_contacts, mask_state
from push_perception.transforms import wrap_angle
from push_planner.planning.causes import (CAUSE_NO_CANDIDATE, CAUSE_NONE, CAUSE_OUT_OF_VIEW, CAUSE_STEP_LIMIT,
                                          CAUSE_TIPPED_OVER)
from push_planner.planning.costs import DEG_PER_CM
from push_planner.planning.goal import Goal, GoalErrors, goal_errors, goal_mask, in_goal_region
from push_planner.planning.greedy import greedy_push, greedy_variants
from push_planner.planning.limits import footprint_in_view, start_clearance, view_box
from push_planner.planning.lookahead import SearchConfig, SearchResult, cost_to_go, search
from push_planner.planning.orientation import (CONTINUOUS, SHAPE_LOST_OVERLAP, YawTracker, symmetric_error,
                                               symmetry_order)
from push_planner.planning.pcom_fit import PcomFit
from push_planner.planning.push_memory import MemoryConfig, PushMemory
from push_planner.planning.stage2 import (MIN_INCIDENCE, SOURCES, candidate_pushes, check_fde, choose_push,
                                          predict_changes)
from push_planner.planning.short_pushes import full_length, scaled, shortened, travel_share
from push_planner.planning.subgoal import make_subgoal
from push_planner.planning.tipping import TipModel, safe_pushes

STAGE_TRANSLATE, STAGE_ORIENT, STAGE_DONE = 1, 2, 3
SEARCHES = ('subgoal', 'lookahead')
STAGE1_CHOICES = ('turn', 'cost', 'lookahead')
ALTERNATIVES = 5            # next-best stage-2 pushes a Decision carries (for /push/markers)
OUTCOME_NONE, OUTCOME_SUCCEEDED, OUTCOME_FAILED, OUTCOME_REJECTED = 0, 1, 2, 3


@dataclass
class PlannerConfig:
    """Every tunable of the planner (the planner node declares one parameter per field)."""

    candidates: int = 500                  # stage-2 candidates per decision
    candidate_source: str = 'cap'          # 'cap' or 'uniform' (baseline)
    subgoal_max_translation: float = 0.02  # m per sub-goal
    subgoal_max_rotation_deg: float = 15.0
    deg_per_cm: float = DEG_PER_CM               # stage-2 cost: this many degrees weigh as 1 cm
    stage1_tolerance: float = 0.02         # m: stage 1 hands over to stage 2 below this
    stage1_max_steps: int = 30
    stage2_max_steps: int = 26             # the paper's limit
    position_tolerance: float = POSITION_TOLERANCE       # goal region (m; contract.yaml's)
    orientation_tolerance_deg: float = ORIENTATION_TOLERANCE_DEG
    stop_margin: float = 0.005             # the planner stops this far inside the goal region (m) ...
    stop_margin_deg: float = 2.0           # ... and (deg): a margin for its mask-based estimate
                                           # (the VCOM's error: bench_vcom)
    push_forward: float = 0.025            # the paper's convention: end beyond first contact (m)
    stage1_approach: float = 0.02          # stage-1 start before the first contact (m)
    stage1_lateral_offset: float = 0.0     # > 0: stage 1 also tries lines 1x .. `stage1_lateral_lines`x
                                           # this far beside the PCOM and takes one by its FDE
                                           # prediction (`stage1_choice`) (m)
    stage1_lateral_lines: int = 2          # lines on each side of the PCOM's
    stage1_choice: str = 'turn'            # of those lines: 'turn' (the predicted turn helps the goal
                                           # yaw most), 'cost' (the look-ahead's cost-to-go of the
                                           # predicted pose is lowest) or 'lookahead' (the look-ahead
                                           # search with those lines as its first pushes ranks it best)
    stage1_lookahead_after: int = 0        # > 0: from this many stage-1 pushes on, choose as
                                           # 'lookahead' does, whatever `stage1_choice` says
    stage1_min_incidence: float = MIN_INCIDENCE  # ... only lines that meet the contact normal at
                                           # cos >= this (stage 2's filter of grazing pushes)
    stage1_side_directions_deg: float = 0.0  # > 0: ... also on directions turned 1x ..
                                           # `stage1_side_directions`x this far either side of the goal's
    stage1_side_directions: int = 1
    stage1_yaw_distance: float = 0.0       # > 0: stage 1's choice (and its look-ahead) weighs the
                                           # yaw error by min(1, this / position error) (m)
    track_yaw: bool = False                # orientation from the tracked yaw and the detected symmetry
    push_memory: bool = False              # with track_yaw: correct the FDE near this episode's pushes
    push_memory_angle_deg: float = MemoryConfig.angle_scale_deg  # ... stored pushes whose direction
                                           # differs by this much weigh exp(-1/2)
    pcom_fit: bool = False                 # with track_yaw: refine the PCOM estimate by the FDE's fit
                                           # to this episode's pushes (planning/pcom_fit.py)
    stage2_search: str = 'subgoal'         # 'subgoal' (the paper's one step) or 'lookahead'
    lookahead_depth: int = 3               # pushes per searched sequence
    lookahead_beam: int = 6                # nodes expanded per depth
    lookahead_branch: int = 48             # uniform pushes per expanded node
    lookahead_uniform_roots: int = 0       # uniform root pushes added to the sampled candidates
    stage2_short_pushes: int = 0           # > 0: the look-ahead also tries each root push stopped at
                                           # 1/2 .. 1/2^this of its travel (planning/short_pushes.py)
    lookahead_target_position: float = 0.025     # m: the look-ahead aims this far inside ...
    lookahead_target_orientation_deg: float = 5.0  # ... and this (deg)
    lookahead_push_rotation_deg: float = SearchConfig.per_push_rotation_deg  # the cost-to-go counts this
                                           # much yaw error (deg) as one push, as it does
                                           # SearchConfig.per_push_translation of position
    object_height: float = 0.0             # m: > 0: pushes that would tip the object over are never
                                           # chosen (planning/tipping.py); 0 = unknown, no check
    tip_friction: float = 0.5              # ... the table's friction coefficient it assumes
    tip_margin: float = 0.003              # ... m the lever must exceed friction x contact height by
    tip_spread_deg: float = 20.0           # ... along the push and directions turned this far either way
    tip_pcom_radius: float = 0.0           # ... m: from every point this close to the PCOM planned with
    seed: int = 0

    def check(self) -> None:
        """ValueError naming the first bad field."""
        if self.candidate_source not in SOURCES:
            raise ValueError(f'candidate_source must be one of {SOURCES}, got {self.candidate_source!r}')
        if self.stage1_choice not in STAGE1_CHOICES:
            raise ValueError(f'stage1_choice must be one of {STAGE1_CHOICES}, got {self.stage1_choice!r}')
        if self.stage2_search not in SEARCHES:
            raise ValueError(f'stage2_search must be one of {SEARCHES}, got {self.stage2_search!r}')
        for name in ('candidates', 'stage1_max_steps', 'stage2_max_steps', 'lookahead_depth',
                     'lookahead_beam', 'lookahead_branch'):
            if int(getattr(self, name)) < (0 if name.endswith('max_steps') else 1):
                raise ValueError(f'{name} must be positive, got {getattr(self, name)}')
        for name in ('lookahead_uniform_roots', 'stage2_short_pushes', 'stage1_lateral_lines', 'stage1_side_directions',
                     'stage1_lookahead_after'):
            if int(getattr(self, name)) < 0:
                raise ValueError(f'{name} must be non-negative, got {getattr(self, name)}')
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, float) and not (math.isfinite(v) and v >= 0):
                raise ValueError(f'{f.name} must be non-negative and finite, got {v}')
        if self.stage1_side_directions * self.stage1_side_directions_deg >= 90:
            raise ValueError('stage-1 pushes must head toward the goal: stage1_side_directions x '
                             f'stage1_side_directions_deg must stay below 90 deg, got '
                             f'{self.stage1_side_directions} x {self.stage1_side_directions_deg}')
        if self.lookahead_push_rotation_deg <= 0:
            raise ValueError(f'lookahead_push_rotation_deg must be positive, got {self.lookahead_push_rotation_deg}')
        if self.stage1_min_incidence > 1:
            raise ValueError(f'stage1_min_incidence is a cosine, at most 1, got {self.stage1_min_incidence}')
        if self.stop_margin >= self.position_tolerance or self.stop_margin_deg >= self.orientation_tolerance_deg:
            raise ValueError('the stop margins must be smaller than the goal region')


def _fanned(step: float, count: int) -> list[float]:
    """0, then -step, +step, -2 step, +2 step, .. up to count steps each way (only 0 if step is 0)."""
    return [0.0] + ([k * side * step for k in range(1, count + 1) for side in (-1, 1)] if step > 0 else [])


@dataclass(frozen=True)
class Decision:
    """What to do next. start/end are None when done."""

    stage: int                 # STAGE_* of this push (STAGE_DONE when done)
    step: int                  # pushes of this stage including this one (when done: in the last stage)
    start: np.ndarray | None
    end: np.ndarray | None
    position_error: float      # m
    orientation_error: float   # |rad|
    ambiguous: bool
    done: bool
    outcome: int               # OUTCOME_*
    reason: str                # why the episode ended, or a note on how the push was chosen
    dyaw: float = 0.0          # signed orientation error (rad)
    subgoal: np.ndarray | None = None     # stage 2: the required change (dx, dy, dyaw)
    predicted: np.ndarray | None = None   # stage 2: FDE's prediction for the chosen push
    planning_time: float = 0.0            # s spent in decide()
    alternatives: np.ndarray | None = None  # stage 2: (K, 4) the next-best pushes (start, end)
    pcom: np.ndarray | None = None        # the PCOM it planned with (the given one, or pcom_fit's)
    pcom_std: float = float('nan')        # pcom_fit's posterior spread of it (m; NaN without the fit)
    cause: int = CAUSE_NONE               # when done and not succeeded: causes.CAUSE_* (why)


def stage1_lines(state: MaskState, goal_xy, pcom, cfg: PlannerConfig, forward: float, clearance: float):
    """The full planner's stage-1 candidates: lines beside the PCOM, toward goal_xy and on the
    side directions. (pushes, starts, ends, their first contacts, eligible: those that meet the
    contour at cos >= `stage1_min_incidence`), or None if no line is eligible."""
    pushes = greedy_variants(state, goal_xy, pcom, _fanned(cfg.stage1_lateral_offset, cfg.stage1_lateral_lines),
                             forward, cfg.stage1_approach, clearance=clearance,
                             turns_deg=_fanned(cfg.stage1_side_directions_deg, cfg.stage1_side_directions))
    if not pushes:
        return None
    starts, ends = np.stack([p.start for p in pushes]), np.stack([p.end for p in pushes])
    c = first_contacts(state.contour, state.normals, starts, ends)
    direction = (ends - starts) / np.linalg.norm(ends - starts, axis=1, keepdims=True)
    eligible = c.touch & (-(direction * c.normal).sum(1) >= cfg.stage1_min_incidence)
    return (pushes, starts, ends, c, eligible) if eligible.any() else None


class TwoStagePlanner:
    """Plans one episode at a time with the given models (CAP, FDE in eval mode)."""

    def __init__(self, cap, fde, camera: CameraModel, config: PlannerConfig | None = None):
        self.config = config or PlannerConfig()
        self.config.check()
        self.cap, self.fde, self.camera = cap, check_fde(fde), camera
        self.goal: Goal | None = None
        self.goal_mask: np.ndarray | None = None
        self._rng = np.random.default_rng(self.config.seed)
        self._generator = torch.Generator().manual_seed(self.config.seed)
        self.stage = STAGE_DONE
        self.steps = {STAGE_TRANSLATE: 0, STAGE_ORIENT: 0}
        self.clearance = start_clearance(camera)
        self.view = view_box(camera)
        self._yaw: YawTracker | None = None
        self._expected_turn = 0.0       # the FDE's predicted turn of the last push (yaw tracking)
        self._memory: PushMemory | None = None
        self._last_push: tuple | None = None   # (contact, direction, vcom, yaw, predicted, end, normal,
                                               # area) for the memory and the PCOM fit
        self._fit: PcomFit | None = None
        self._radius = 0.0
        self._state: MaskState | None = None

    def start(self, goal: Goal, mask: np.ndarray, state: MaskState | None = None) -> None:
        """Begin an episode toward `goal` from `mask`; ValueError if the mask shows no object."""
        state = state if state is not None else mask_state(mask, self.camera)
        if not state.valid:
            raise ValueError(f'no object in the mask at goal time: {state.reason}')
        self._radius = float(np.linalg.norm(state.contour - state.vcom, axis=1).max())
        if not footprint_in_view(goal.position, self._radius, self.view):
            raise ValueError(f'goal ({goal.x:.3f}, {goal.y:.3f}) would put the object (radius '
                             f'{self._radius * 100:.1f} cm) outside the camera view')
        self.goal = goal
        self.goal_mask = goal_mask(mask, state, self.camera, goal)
        if self.config.track_yaw:
            self._yaw = YawTracker(self.camera, mask, symmetry_order(state, self.camera))
            self._memory = (PushMemory(MemoryConfig(angle_scale_deg=self.config.push_memory_angle_deg))
                            if self.config.push_memory else None)
            self._fit = PcomFit(self.fde, state.contour, state.vcom) if self.config.pcom_fit else None
        self._last_push = None
        self.stage = STAGE_TRANSLATE
        self.steps = {STAGE_TRANSLATE: 0, STAGE_ORIENT: 0}

    def stop(self) -> None:
        """End the episode from outside (a rejected push, a lost mask, a newer goal)."""
        self.stage = STAGE_DONE

    @property
    def symmetry(self) -> int:
        """The shape's symmetry order the goal yaw is taken modulo: the yaw tracker's (1 without)."""
        return self._yaw.order if self._yaw is not None else 1

    @property
    def total_steps(self) -> int:
        return self.steps[STAGE_TRANSLATE] + self.steps[STAGE_ORIENT]

    def errors(self, mask: np.ndarray, state: MaskState) -> GoalErrors:
        """The errors to the goal; with track_yaw, the orientation from the tracked yaw (as of the
        last decide()) modulo the detected symmetry."""
        if self._yaw is None:
            return goal_errors(mask, state, self.goal_mask, self.goal, self.camera)
        d = self.goal.position - state.vcom
        return GoalErrors(float(d[0]), float(d[1]), self._yaw.error_to(self.goal.yaw), False)

    def decide(self, mask: np.ndarray, state: MaskState, pcom) -> Decision:
        """The next push from the current mask, its state and the PCOM estimate, or the end."""
        if self.goal is None or self.stage == STAGE_DONE:
            raise RuntimeError('decide() needs start() first')
        t0 = time.perf_counter()
        if not state.valid:
            return self._end(None, OUTCOME_FAILED, CAUSE_OUT_OF_VIEW, f'lost the object: {state.reason}', t0)
        cfg = self.config
        self._state, self._pcom, self._pcom_std = state, np.asarray(pcom, float), math.nan
        if self._yaw is not None:
            self._yaw.update(mask, self._expected_turn)
            self._expected_turn = 0.0
            if self._yaw.overlap < SHAPE_LOST_OVERLAP:      # a tilted object's mask is not its footprint
                return self._end(None, OUTCOME_FAILED, CAUSE_TIPPED_OVER, f'the outline no longer matches the '
                                 f'first mask (best overlap {self._yaw.overlap:.2f} < {SHAPE_LOST_OVERLAP}): the '
                                 'object has tipped over or was lifted or replaced', t0)
            self._remember(state)
            if self._fit is not None:
                pcom, self._pcom_std = self._fit.estimate(pcom, state.vcom, self._yaw.yaw)
                self._pcom = pcom
        err = self.errors(mask, state)
        if in_goal_region(err, cfg.position_tolerance - cfg.stop_margin,
                          math.radians(cfg.orientation_tolerance_deg - cfg.stop_margin_deg)):
            return self._end(err, OUTCOME_SUCCEEDED, CAUSE_NONE,
                             f'in the goal region after {self.total_steps} pushes{self._twin_note()}', t0)
        note = ''
        if self.stage == STAGE_TRANSLATE:
            if err.position <= cfg.stage1_tolerance:
                self.stage = STAGE_ORIENT
            elif self.steps[STAGE_TRANSLATE] >= cfg.stage1_max_steps:
                self.stage = STAGE_ORIENT
                note = (f'stage 1 step limit {cfg.stage1_max_steps} reached at '
                        f'{err.position * 100:.1f} cm; ')
            else:
                decision = self._translate(state, err, pcom, t0)
                if decision is not None:
                    return decision
                note = 'stage 1: no push toward the goal is safe from tipping the object over; '
                if self.steps[STAGE_ORIENT] < cfg.stage2_max_steps:   # one stage-2 push, then stage 1 again
                    return self._orient(mask, state, err, pcom, note, t0)
        if self.steps[STAGE_ORIENT] >= cfg.stage2_max_steps:
            return self._end(err, OUTCOME_FAILED, CAUSE_STEP_LIMIT,
                             f'stage 2 step limit {cfg.stage2_max_steps} reached: position error '
                             f'{err.position * 100:.1f} cm, orientation error '
                             f'{math.degrees(err.orientation):.1f} deg', t0)
        return self._orient(mask, state, err, pcom, note, t0)

    def _twin_note(self) -> str:
        """'' unless the goal yaw was reached only modulo the shape's symmetry: then how far the
        tracked yaw is from the goal yaw itself (a near-symmetric shape that the masks cannot tell
        from a symmetric one would be that far off)."""
        if self._yaw is None or self.symmetry in (1, CONTINUOUS):
            return ''
        exact = abs(wrap_angle(self.goal.yaw - self._yaw.yaw))
        if exact <= math.radians(self.config.orientation_tolerance_deg):
            return ''
        return (f', modulo the {self.symmetry}-fold symmetry the shape shows '
                f'({math.degrees(exact):.0f} deg from the goal yaw itself)')

    def _translate(self, state, err: GoalErrors, pcom, t0) -> Decision | None:
        """Stage 1's push, or its end; None when no push toward the goal is safe from tipping."""
        cfg = self.config
        push, contact, normal, predicted = None, None, None, None
        if cfg.stage1_lateral_offset > 0:
            push, contact, normal, predicted = self._turning_greedy(state, err, pcom)
        if push is None:
            push = greedy_push(state, self.goal.position, pcom, cfg.push_forward, cfg.stage1_approach,
                               clearance=self.clearance)
        if push is None:
            return self._end(err, OUTCOME_FAILED, CAUSE_NO_CANDIDATE,
                             'stage 1: no push toward the goal fits the workspace', t0)
        if predicted is None and not self._safe(push.start[None], push.end[None])[0]:
            return None                 # stage 2 looks for a safe push in every direction
        self.steps[STAGE_TRANSLATE] += 1
        return self._push(STAGE_TRANSLATE, push.start, push.end, err, push.reason, t0,
                          predicted=predicted, contact=contact, normal=normal)

    def _turning_greedy(self, state, err: GoalErrors, pcom):
        """(push, its first contact and normal, its predicted change) of the stage-1 lines beside the
        PCOM, toward the goal and on the side directions: the best by `stage1_choice` of those that
        meet the contour at cos >= `stage1_min_incidence`; all None if none does."""
        cfg = self.config
        lines = stage1_lines(state, self.goal.position, pcom, cfg, cfg.push_forward, self.clearance)
        if lines is None:
            return None, None, None, None
        pushes, starts, ends, c, eligible = lines
        eligible = eligible & self._safe(starts, ends)
        if not eligible.any():
            return None, None, None, None
        choice = cfg.stage1_choice
        yaw_weight = (min(1.0, cfg.stage1_yaw_distance / err.position)
                      if cfg.stage1_yaw_distance > 0 and err.position > 0 else 1.0)
        if 0 < cfg.stage1_lookahead_after <= self.steps[STAGE_TRANSLATE]:
            choice = 'lookahead'
        if choice == 'lookahead':
            idx = np.flatnonzero(eligible)
            result, predicted = search(self.fde, state, pcom, self.goal.position, err.dyaw, self.symmetry,
                                       (starts[idx], ends[idx], c.point[idx], c.normal[idx]),
                                       self._search_config(yaw_weight), self.view, self._rng, self.clearance,
                                       cfg.push_forward, self._stage1_changes)
            if result.index < 0:
                return None, None, None, None
            k = int(idx[result.index])
            return pushes[k], c.point[k], c.normal[k], predicted[result.index]
        predicted = self._stage1_changes(starts, ends, c.point, c.normal, state.vcom, pcom, state.area)
        eligible &= np.all(np.isfinite(predicted), axis=1)
        if not eligible.any():
            return None, None, None, None
        predicted = np.nan_to_num(predicted)
        turn_left = symmetric_error(err.dyaw - predicted[:, 2], self.symmetry)
        if choice == 'cost':
            left = np.column_stack([err.dx - predicted[:, 0], err.dy - predicted[:, 1], turn_left])
            score = cost_to_go(left, self._search_config(yaw_weight))
        else:
            score = np.abs(turn_left)
        k = int(np.argmin(np.where(eligible, score, np.inf)))
        return pushes[k], c.point[k], c.normal[k], predicted[k]

    def _orient(self, mask, state, err: GoalErrors, pcom, note: str, t0) -> Decision:
        cfg = self.config
        sub = make_subgoal(mask, self.camera, err.dx, err.dy, err.dyaw, cfg.subgoal_max_translation,
                           math.radians(cfg.subgoal_max_rotation_deg))
        if cfg.stage2_search == 'lookahead':
            return self._lookahead(mask, state, err, pcom, sub, note, t0)
        choice = choose_push(self.cap, self.fde, self.camera, mask, state, sub.mask, sub.change, pcom,
                             cfg.candidates, cfg.candidate_source, cfg.deg_per_cm, cfg.push_forward,
                             self._rng, self._generator, clearance=self.clearance)
        if choice.start is None:
            return self._end(err, OUTCOME_FAILED, CAUSE_NO_CANDIDATE, f'stage 2: {note}{choice.reason}', t0)
        self.steps[STAGE_ORIENT] += 1
        return self._push(STAGE_ORIENT, choice.start, choice.end, err,
                          f'{note}{choice.valid}/{choice.sampled} candidates valid', t0,
                          sub.change, choice.predicted, choice.alternatives)

    def _lookahead(self, mask, state, err: GoalErrors, pcom, sub, note: str, t0) -> Decision:
        cfg = self.config
        roots = candidate_pushes(self.cap, self.camera, mask, state, sub.mask, pcom, cfg.candidates,
                                 cfg.candidate_source, cfg.push_forward, self._rng, self._generator,
                                 self.clearance)
        sampled, extra = len(roots[0]), None
        if cfg.lookahead_uniform_roots > 0:
            extra = candidate_pushes(None, self.camera, mask, state, sub.mask, pcom, cfg.lookahead_uniform_roots,
                                     'uniform', cfg.push_forward, self._rng, self._generator, self.clearance)
            roots = tuple(np.concatenate([a, b]) for a, b in zip(roots, extra))
        if len(roots[0]) == 0:
            return self._end(err, OUTCOME_FAILED, CAUSE_NO_CANDIDATE, f'stage 2: {note}none of {cfg.candidates} '
                             f'{cfg.candidate_source} candidates touches the object inside the workspace', t0)
        safe = self._safe(roots[0], roots[1])
        if not safe.any():
            return self._end(err, OUTCOME_FAILED, CAUSE_NO_CANDIDATE, f'stage 2: {note}{self._unsafe_reason(len(safe))}', t0)
        if not safe.all():
            roots = tuple(a[safe] for a in roots)
            note += f'{int((~safe).sum())} candidates dropped as unsafe from tipping; '
        if cfg.stage2_short_pushes > 0:
            roots = shortened(roots, cfg.stage2_short_pushes, cfg.push_forward)
        result, predicted = self._stage2_search(state, pcom, err, roots)
        if result.index < 0:
            return self._end(err, OUTCOME_FAILED, CAUSE_NO_CANDIDATE,
                             f'stage 2: {note}no candidate keeps the object in view', t0)
        self.steps[STAGE_ORIENT] += 1
        i = result.index
        others = result.ranking[1:ALTERNATIVES + 1]
        return self._push(STAGE_ORIENT, roots[0][i], roots[1][i], err,
                          f'{note}look-ahead: {sampled}/{cfg.candidates} candidates valid'
                          + (f' and {len(extra[0])}/{cfg.lookahead_uniform_roots} uniform roots' if extra else '')
                          + f', {result.evaluated} predictions, {result.value:.1f} pushes to go',
                          t0, sub.change, predicted[i], np.hstack([roots[0][others], roots[1][others]]),
                          contact=roots[2][i], normal=roots[3][i])

    def _safe(self, starts, ends) -> np.ndarray:
        """(N,) bool: the pushes that do not tip the object over (planning/tipping.py), judged on
        the current contour and the PCOM planned with (all of them without a known height)."""
        s = self._state
        return safe_pushes(s.contour, self._pcom, starts, ends, self._tip_model(), fallback=s.vcom,
                           camera=(self.camera.position, self.camera.plane_height))

    def _tip_model(self) -> TipModel:
        cfg = self.config
        return TipModel(cfg.object_height, cfg.tip_friction, cfg.tip_margin, cfg.tip_spread_deg,
                        cfg.tip_pcom_radius)

    def _unsafe_reason(self, n: int) -> str:
        t = self._tip_model()
        return (f'no push is safe from tipping the object over: none of {n} candidates has the lever of '
                f'{t.required_lever * 100:.1f} cm it needs (height {t.height * 100:.1f} cm, table '
                f'friction {t.friction:g}' + (f', from every PCOM within {t.pcom_radius * 1000:.0f} mm of the '
                                              'estimate' if t.pcom_radius > 0 else '') + ')')

    def _search_config(self, yaw_weight: float = 1.0) -> SearchConfig:
        cfg = self.config
        return SearchConfig(cfg.lookahead_depth, cfg.lookahead_beam, cfg.lookahead_branch,
                            per_push_rotation_deg=cfg.lookahead_push_rotation_deg / yaw_weight,
                            target_position=cfg.lookahead_target_position,
                            target_orientation_deg=cfg.lookahead_target_orientation_deg)

    def _stage2_search(self, state, pcom, err: GoalErrors, roots) -> tuple[SearchResult, np.ndarray]:
        """The look-ahead over stage 2's root pushes (starts, ends, contacts, normals)."""
        return search(self.fde, state, pcom, self.goal.position, err.dyaw, self.symmetry, roots,
                      self._search_config(), self.view, self._rng, self.clearance, self.config.push_forward,
                      self.root_changes)

    def _stage1_changes(self, starts, ends, contacts, normals, vcom, pcom, area) -> np.ndarray:
        """(N, 3) the changes stage 1 ranks its lines by (rows of NaN: lines it drops)."""
        return self.root_changes(starts, ends, contacts, normals, vcom, pcom, area)

    def root_changes(self, starts, ends, contacts, normals, vcom, pcom, area) -> np.ndarray:
        """The forward model of the look-ahead's first push: the FDE, corrected by the push memory, of
        the full-length push along its line, scaled to its travel (planning/short_pushes.py)."""
        share = self._shares(starts, ends)
        full = full_length(starts, ends, share, self.config.push_forward)
        return scaled(self._corrected(predict_changes(self.fde, full, contacts, normals, vcom, pcom, area),
                                      contacts, full - np.asarray(starts), vcom), share)

    def _shares(self, starts, ends) -> np.ndarray:
        """(N,) the pushes' travel shares (planning/short_pushes.py): 1 unless short pushes are on."""
        if self.config.stage2_short_pushes == 0:
            return np.ones(len(np.atleast_2d(starts)))
        s = self._state
        return travel_share(s.contour, s.normals, starts, ends, self.config.push_forward)

    def _corrected(self, predicted, contacts, directions, vcom) -> np.ndarray:
        if self._memory is None:
            return predicted
        return self._memory.correct(predicted, contacts, directions, vcom, self._yaw.yaw)

    def _remember(self, state: MaskState) -> None:
        """The last push's residual into the memory, now that the mask shows what it did."""
        if self._last_push is not None and state.valid:
            contact, direction, vcom, yaw, predicted, end, normal, area, share = self._last_push
            observed = np.array([*(np.asarray(state.vcom, float) - vcom), self._yaw.yaw - yaw]) / share
            weight = share ** 2        # the scaled-up residual of a short push is 1 / share as noisy
            if self._memory is not None:
                self._memory.add(contact, direction, vcom, yaw, predicted, observed, weight)
            if self._fit is not None:
                self._fit.add(end, contact, normal, vcom, yaw, area, observed, weight)
        self._last_push = None

    def _push(self, stage, start, end, err: GoalErrors, reason, t0, subgoal=None, predicted=None,
              alternatives=None, contact=None, normal=None):
        """The Decision for a push; with yaw tracking also its predicted turn and, for the push
        memory and the PCOM fit, its first contact and normal (computed here unless the caller has
        them with its prediction)."""
        start, end = np.asarray(start, float), np.asarray(end, float)
        if self._yaw is not None:
            s = self._state
            if predicted is None or normal is None:
                c = first_contacts(s.contour, s.normals, start[None], end[None])
                contact, normal = (c.point[0], c.normal[0]) if c.touch[0] else (None, None)
                if predicted is None:
                    predicted = (self._corrected(predict_changes(self.fde, end[None], c.point, c.normal, s.vcom,
                                                                 self._pcom, s.area), c.point,
                                                 (end - start)[None], s.vcom)[0] if c.touch[0] else np.zeros(3))
            self._expected_turn = float(predicted[2])
            if (self._memory is not None or self._fit is not None) and contact is not None:
                share = self._shares(start[None], end[None])
                full = full_length(start[None], end[None], share, self.config.push_forward)[0]
                share = float(share[0]) if share[0] > 0 else 1.0    # as the full push (memory, fit)
                self._last_push = (np.asarray(contact, float), end - start, np.asarray(s.vcom, float),
                                   self._yaw.yaw, np.asarray(predicted, float) / share, full, normal,
                                   s.area, share)
        return Decision(stage, self.steps[stage], start, end, err.position, err.orientation,
                        err.ambiguous, False, OUTCOME_NONE, reason, err.dyaw, subgoal, predicted, time.perf_counter() - t0, alternatives,
                        self._pcom, self._pcom_std)

    def _end(self, err: GoalErrors | None, outcome: int, cause: int, reason: str, t0) -> Decision:
        last = self.stage
        self.stage = STAGE_DONE
        pos, ori = (err.position, err.orientation) if err else (float('nan'), float('nan'))
        return Decision(STAGE_DONE, self.steps.get(last, 0), None, None, pos, ori,
                        bool(err.ambiguous) if err else False, True, outcome, reason,
                        err.dyaw if err else float('nan'), planning_time=time.perf_counter() - t0, cause=cause)
