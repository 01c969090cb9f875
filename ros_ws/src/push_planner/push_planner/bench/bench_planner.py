"""Timing of the planner's hot paths, one JSON line {"name", "value", "unit"} per number.

`bench_planner [--candidates 500] [--threads 1] [--repeats 30]`: an L-shaped mask from a real
PushWorld (fast mode) and untrained-size CAP, FDE and PPE (inference cost does not depend on the
weights). Times, medians over repeats: one stage-2 decision of the paper's method (crops, CAP
sampling, re-projection, contact features, FDE, choice) and of the full planner (the same
candidates, then the look-ahead search, plus the yaw tracking of each decision; again on a square,
whose yaw tracking also weighs the evidence for its order-4 symmetry at three turns), the goal errors
(relative_pose) the paper's planner computes per decision besides, one greedy stage-1 push, and one
PPE update (crops, contact, LSTM step). bench_decision_parts times whole decisions inside trials.
"""
from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from push_perception.cli import parse_strict
from push_perception.geometry import CameraModel, mask_state
from push_planner.models.cap import CAP
from push_planner.planning.frames import Frame, update_tracker
from push_planner.models.fde import FDE
from push_planner.planning.goal import Goal, goal_errors, goal_mask
from push_planner.planning.greedy import greedy_push
from push_planner.planning.limits import start_clearance
from push_planner.models.ppe import PPE, PpeTracker
from push_planner.planning.stage2 import choose_push
from push_planner.planning.presets import preset_config
from push_planner.planning.subgoal import make_subgoal
from push_planner.planning.two_stage import STAGE_ORIENT, TwoStagePlanner
from push_planner.bench.emit import emit as _emit

L_BLOCK = [[0.0, 0.0], [0.08, 0.0], [0.08, 0.03], [0.03, 0.03], [0.03, 0.07], [0.0, 0.07]]
SQUARE = [[-0.035, -0.035], [0.035, -0.035], [0.035, 0.035], [-0.035, 0.035]]


def _median_ms(fn, repeats: int) -> float:
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1000 * float(np.median(times))


def _scene(outline=L_BLOCK):
    """(camera, mask before, mask after one push, start, end) of a block (an L unless given) in a
    fast PushWorld."""
    from push_sim.objects import ObjectSpec
    from push_sim.world import PushWorld
    world = PushWorld('fast')
    try:
        spec = ObjectSpec('block', 'polygon', 0.04, 0.3, 0.5, tuple(map(tuple, outline)), pcom=(0.01, 0.0))
        world.reset(spec, (-0.03, -0.03, 0.4))
        camera = CameraModel.from_dict(world.camera_info())
        mask = world.render_mask()
        state = mask_state(mask, camera)
        push = greedy_push(state, (0.1, 0.0), state.vcom, clearance=start_clearance(camera))
        world.push(push.start, push.end)
        return camera, mask, world.render_mask(), push.start, push.end
    finally:
        world.close()


def _lookahead_decision(cap, fde, camera, mask, state, goal: Goal, n: int):
    """A function making one stage-2 decision of the full planner on the mask (yaw tracking, the
    symmetry evidence after the first call, the look-ahead search)."""
    full = TwoStagePlanner(cap, fde, camera, preset_config('full', candidates=n))
    full.start(goal, mask, state)

    def decide():
        full.stage, full.steps[STAGE_ORIENT] = STAGE_ORIENT, 0
        return full.decide(mask, state, state.vcom)
    return decide


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--candidates', type=int, default=500)
    parser.add_argument('--threads', type=int, default=1, help='torch CPU threads')
    parser.add_argument('--repeats', type=int, default=30)
    args = parse_strict(parser, argv)
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    camera, mask, mask_after, start, end = _scene()
    state, state_after = mask_state(mask, camera), mask_state(mask_after, camera)
    cap, fde = CAP().eval(), FDE().eval()
    clearance = start_clearance(camera)
    goal = Goal(0.1, 0.05, 0.6)
    gmask = goal_mask(mask, state, camera, goal)
    err = goal_errors(mask, state, gmask, goal, camera)
    sub = make_subgoal(mask, camera, err.dx, err.dy, err.dyaw)
    gen = torch.Generator().manual_seed(0)
    rng = np.random.default_rng(0)
    n = args.candidates
    for source in ('cap', 'uniform'):
        ms = _median_ms(lambda: choose_push(cap, fde, camera, mask, state, sub.mask, sub.change,
                                            state.vcom, n, source, rng=rng, generator=gen,
                                            clearance=clearance), args.repeats)
        _emit(f'stage2_decision_{source}_{n}_candidates', ms, 'ms')
    _emit(f'stage2_lookahead_decision_{n}_candidates',
          _median_ms(_lookahead_decision(cap, fde, camera, mask, state, goal, n), args.repeats), 'ms')
    square_camera, square_mask = _scene(SQUARE)[:2]
    decision = _lookahead_decision(cap, fde, square_camera, square_mask, mask_state(square_mask, square_camera),
                                   goal, n)
    _emit(f'stage2_lookahead_decision_square_{n}_candidates', _median_ms(decision, args.repeats), 'ms')
    _emit('subgoal_mask', _median_ms(lambda: make_subgoal(mask, camera, err.dx, err.dy, err.dyaw),
                                     args.repeats), 'ms')
    _emit('goal_errors_relative_pose', _median_ms(lambda: goal_errors(mask, state, gmask, goal, camera),
                                                  args.repeats), 'ms')
    _emit('stage1_greedy_push', _median_ms(lambda: greedy_push(state, goal.position, state.vcom, clearance=clearance),
                                           args.repeats), 'ms')
    tracker = PpeTracker(PPE())
    before, after = Frame(mask, state), Frame(mask_after, state_after)
    _emit('ppe_update', _median_ms(lambda: update_tracker(tracker, camera, before, after, start, end),
                                   args.repeats), 'ms')


if __name__ == '__main__':
    main()
