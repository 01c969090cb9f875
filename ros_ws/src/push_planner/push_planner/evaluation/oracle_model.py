"""The oracle baselines: the simulator itself as a forward model of the planner (evaluation only).

`OracleModelPlanner` is a TwoStagePlanner whose stage 2 re-scores its own shortlist in the
simulator; stage 1 is unchanged. With the full planner's look-ahead, the search runs as usual (the
planner's own model for every push), then the `candidates` first pushes it ranks best are
simulated on a copy of the physics state and searched again as the only roots, their first push
with its true change and the deeper ones with the FDE: the ceiling that a better one-step model
would give the search, among the first pushes the search itself would take.
With the paper's sub-goal search, a stage-2 decision draws the same CAP candidates the planner drew
(a generator seeded like the planner's, advanced in step with it), keeps the `candidates` that
survive re-projection and that the FDE ranks best by the planner's own cost (`costs.change_cost`),
tries each on a copy of the physics state (save_state, push, measure, restore_state) and executes
the one whose true change (centroid displacement, yaw change) is closest to the required change
in that cost. Both ceilings thus re-score the planner's own shortlist. Its planning time includes the planner's own
FDE decision, computed and discarded (a `scorer` hook in stage2.choose_push would avoid it).

`OracleStage1Planner` (the `oracle-stage1` method) ranks stage 1's lines by their simulated
changes in place of the FDE's (lines the world refuses are dropped); stage 2 is unchanged.
"""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
import torch

from push_perception.geometry import table_crop
from push_perception.transforms import wrap_angle
from push_perception.dataset_schema import CROP_RESOLUTION, CROP_SIZE
from push_planner.planning.costs import change_cost
from push_planner.planning.lookahead import SearchResult, score_roots
from push_planner.planning.stage2 import cap_actions, predict_changes, project_candidates
from push_planner.planning.subgoal import make_subgoal
from push_planner.planning.two_stage import STAGE_ORIENT, PlannerConfig, TwoStagePlanner

# Pushes simulated per stage-2 decision, per stage-2 search, chosen on the validation shapes
# (docs/ARCHITECTURE.md, the oracle-model paragraph, has the paired figures).
DEFAULT_CANDIDATES = {'lookahead': 48, 'subgoal': 16}


def candidates_per_decision(search: str, requested: int | None = None) -> int:
    """The pushes an oracle simulates per decision: `requested`, else the search's default."""
    return DEFAULT_CANDIDATES[search] if requested is None else int(requested)


def simulated_changes(world, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """(N, 3) true (dx, dy, dyaw) of the centroid for each push, each from the current state,
    which is restored afterwards (NaN rows for pushes the world rejects)."""
    state = world.save_state()
    try:
        c0, yaw0 = world.centroid(), world.object_pose()[2]
        out = np.full((len(starts), 3), np.nan)
        for i, (s, e) in enumerate(zip(starts, ends)):
            if world.push(s, e).ok:
                out[i, :2] = world.centroid() - c0
                out[i, 2] = wrap_angle(world.object_pose()[2] - yaw0)
            world.restore_state(state)
        return out
    finally:
        world.discard_state(state)


class OracleModelPlanner(TwoStagePlanner):
    """A TwoStagePlanner whose stage-2 pushes are chosen by simulating candidates in `world`."""

    def __init__(self, cap, fde, camera, config: PlannerConfig, world, candidates: int | None = None):
        super().__init__(cap, fde, camera, config)
        candidates = candidates_per_decision(self.config.stage2_search, candidates)
        if candidates < 1:
            raise ValueError(f'oracle candidates must be positive, got {candidates}')
        self.world, self.candidates = world, candidates
        self._oracle_generator = torch.Generator().manual_seed(self.config.seed)

    def _stage2_search(self, state, pcom, err, roots):
        """The planner's look-ahead, then the same over its best first pushes alone, each with its
        simulated change."""
        result, predicted = super()._stage2_search(state, pcom, err, roots)
        if not len(result.ranking):
            return result, predicted
        top = result.ranking[:self.candidates]
        predicted = np.full_like(predicted, np.nan)
        predicted[top] = simulated_changes(self.world, roots[0][top], roots[1][top])
        again = score_roots(self.fde, state, pcom, self.goal.position, err.dyaw, self.symmetry, predicted,
                            self._search_config(), self.view, self._rng, self.clearance, self.config.push_forward)
        return SearchResult(again.index, again.value, result.evaluated + again.evaluated, again.ranking), predicted

    def decide(self, mask, state, pcom):
        d = super().decide(mask, state, pcom)
        if (d.done or d.stage != STAGE_ORIENT or self.config.candidate_source != 'cap'
                or self.config.stage2_search == 'lookahead'):
            return d
        t0 = time.perf_counter()
        cfg, camera, vcom = self.config, self.camera, np.asarray(state.vcom, float)
        dx, dy = self.goal.position - vcom
        sub = make_subgoal(mask, camera, dx, dy, d.dyaw, cfg.subgoal_max_translation,
                           math.radians(cfg.subgoal_max_rotation_deg))
        crop = table_crop(mask, camera, vcom, CROP_SIZE, CROP_RESOLUTION) > 0
        goal_crop = table_crop(sub.mask, camera, vcom, CROP_SIZE, CROP_RESOLUTION) > 0
        starts, dirs = cap_actions(self.cap, crop, goal_crop, vcom, pcom, cfg.candidates,
                                   self._oracle_generator)
        starts, ends, contacts, normals = project_candidates(state, starts, dirs, cfg.push_forward,
                                                            clearance=self.clearance)
        if len(ends):
            modelled = predict_changes(self.fde, ends, contacts, normals, vcom, pcom, state.area)
            top = np.argsort(change_cost(modelled, sub.change, cfg.deg_per_cm), kind='stable')
            starts, ends = starts[top[:self.candidates]], ends[top[:self.candidates]]
        changes = simulated_changes(self.world, starts, ends)
        ok = np.all(np.isfinite(changes), axis=1)
        if not ok.any():
            return dataclasses.replace(d, reason=f'{d.reason}; oracle: no simulated candidate, '
                                                 'FDE choice kept', planning_time=d.planning_time + time.perf_counter() - t0)
        cost = np.where(ok, change_cost(np.nan_to_num(changes), sub.change, cfg.deg_per_cm), np.inf)
        best = int(np.argmin(cost))
        return dataclasses.replace(d, start=starts[best], end=ends[best], predicted=changes[best],
                                   reason=f'oracle: best of {int(ok.sum())} simulated candidates',
                                   planning_time=d.planning_time + time.perf_counter() - t0)


class OracleStage1Planner(TwoStagePlanner):
    """A TwoStagePlanner whose stage 1 ranks its lines by their changes simulated in `world`."""

    def __init__(self, cap, fde, camera, config: PlannerConfig, world):
        super().__init__(cap, fde, camera, config)
        self.world = world

    def _stage1_changes(self, starts, ends, contacts, normals, vcom, pcom, area) -> np.ndarray:
        return simulated_changes(self.world, starts, ends)
