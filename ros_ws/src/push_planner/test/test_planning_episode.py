"""The in-process fast path: run_episode on a real PushWorld (fast mode) with untrained models."""
import math

import numpy as np
import pytest
import torch

from push_perception.geometry import CameraModel, MaskState, mask_state
from push_planner.models.cap import CAP
from push_planner.evaluation.episode import run_episode
from push_planner.planning.frames import Frame, FrameBuffer, update_tracker
from push_planner.models.fde import FDE
from push_planner.planning.goal import Goal
from push_planner.models.ppe import PPE, PpeTracker
from push_planner.planning.two_stage import (OUTCOME_FAILED, OUTCOME_NONE, OUTCOME_REJECTED, STAGE_DONE, STAGE_ORIENT,
                                    STAGE_TRANSLATE, PlannerConfig, TwoStagePlanner)
from push_sim.objects import ObjectSpec
from push_sim.world import PushWorld

torch.set_num_threads(1)
L_BLOCK = ((0.0, 0.0), (0.08, 0.0), (0.08, 0.03), (0.03, 0.03), (0.03, 0.07), (0.0, 0.07))


@pytest.fixture(scope='module')
def world():
    w = PushWorld('fast')
    yield w
    w.close()


def _planner(world, **cfg):
    torch.manual_seed(0)
    camera = CameraModel.from_dict(world.camera_info())
    return TwoStagePlanner(CAP().eval(), FDE().eval(), camera, PlannerConfig(**cfg))


def _reset(world):
    spec = ObjectSpec('l_block', 'polygon', 0.04, 0.3, 0.5, L_BLOCK, pcom=(0.008, 0.004))
    world.reset(spec, (-0.06, -0.04, 0.3))


@pytest.mark.timeout(120)
def test_episode_runs_and_logs_consistently(world):
    _reset(world)
    planner = _planner(world, candidates=100, stage2_max_steps=3)
    tracker = PpeTracker(PPE())
    goal = Goal(0.1, 0.05, 0.6)
    log = run_episode(world, planner, tracker, goal, 'ppe', keep_masks=True)
    steps = log.steps
    assert steps[-1].stage == STAGE_DONE and all(s.stage != STAGE_DONE for s in steps[:-1])
    assert log.outcome != OUTCOME_NONE and log.reason
    stages = [s.stage for s in steps[:-1]]
    assert stages == sorted(stages) and stages[0] == STAGE_TRANSLATE
    assert log.pushes() == len(steps) - 1 == log.pushes(STAGE_TRANSLATE) + log.pushes(STAGE_ORIENT)
    assert log.pushes(STAGE_ORIENT) <= 3
    # Stage 1 (greedy, through the PCOM estimate) brings the VCOM toward the goal.
    stage1 = [s for s in steps if s.stage == STAGE_TRANSLATE]
    assert len(stage1) >= 3 and stage1[-1].position_error < stage1[0].position_error - 0.05
    for s, nxt in zip(steps[:-1], steps[1:]):
        assert s.push_ok and s.start is not None and s.end is not None
        np.testing.assert_allclose(s.pose_after, nxt.pose, atol=1e-9)      # one world, no gaps
        assert s.planning_time > 0 and s.ppe_time > 0
        assert s.mask is not None and s.mask.shape == (256, 256)
    assert steps[0].step == 1 and np.allclose(steps[0].pcom_estimate, steps[0].vcom)
    assert tracker.steps == log.pushes()
    for s in steps[:-1]:
        if s.stage == STAGE_ORIENT:
            assert s.subgoal is not None and s.predicted is not None
            assert math.hypot(*s.subgoal[:2]) <= 0.02 + 1e-9
    assert log.final_pose is not None and log.goal_mask is not None
    assert log.final_position_error == steps[-1].position_error
    assert abs(steps[0].dyaw - 0.6) < math.radians(2)                     # goal yaw, measured by masks


@pytest.mark.timeout(120)
def test_episode_pcom_sources_and_bad_goals(world):
    _reset(world)
    planner = _planner(world, candidates=50, candidate_source='uniform', stage1_max_steps=2,
                       stage2_max_steps=1)
    log = run_episode(world, planner, None, Goal(0.12, 0.0, 0.0), 'oracle')
    for s in log.steps:
        np.testing.assert_allclose(s.pcom, s.true_pcom, atol=1e-12)
    assert log.pushes() >= 2
    _reset(world)
    log = run_episode(world, planner, None, Goal(0.12, 0.0, 0.0), 'vcom', max_steps=1)
    assert log.outcome == OUTCOME_FAILED and 'step cap 1' in log.reason and log.pushes() == 1
    np.testing.assert_allclose(log.steps[0].pcom, log.steps[0].vcom)
    bad = run_episode(world, planner, None, Goal(0.4, 0.0, 0.0), 'vcom')
    assert bad.outcome == OUTCOME_REJECTED and 'outside the object workspace' in bad.reason and not bad.steps
    with pytest.raises(ValueError, match='tracker'):
        run_episode(world, planner, None, Goal(0.1, 0.0, 0.0), 'ppe')


def test_update_tracker_feeds_the_push_relative_to_the_vcom_before(world):
    _reset(world)
    camera = CameraModel.from_dict(world.camera_info())
    before_mask = world.render_mask()
    before = Frame(before_mask, mask_state(before_mask, camera))
    start, end = before.state.vcom - (0.08, 0.0), before.state.vcom + (0.0, 0.0)
    world.push(start, end)
    after_mask = world.render_mask()
    after = Frame(after_mask, mask_state(after_mask, camera))

    class Spy:
        def update(self, *args):
            self.args = args
            return np.zeros(2)

    spy = Spy()
    update_tracker(spy, camera, before, after, start, end)
    crop, crop_next, action, vcom, vcom_next, contact, normal = spy.args
    assert crop.shape == crop_next.shape == (64, 64) and crop[32, 32] and crop.sum() != crop_next.sum()
    np.testing.assert_allclose(action, [*start, *end])
    np.testing.assert_allclose(vcom, before.state.vcom)
    np.testing.assert_allclose(vcom_next, after.state.vcom)
    assert contact[0] < vcom[0] and normal[0] < -0.5                    # hit on the -x face


def test_frame_buffer_pairs_by_stamp_and_orders_by_arrival():
    buf = FrameBuffer(size=3)
    state = MaskState(False, 'test', 0)
    for stamp in (10, 20, 30):
        buf.add_mask(stamp, np.full((2, 2), stamp))
    assert buf.get(20) is None and buf.latest() is None
    buf.add_state(20, state)
    assert buf.get(20).stamp == 20 and buf.latest().stamp == 20
    count = buf.count
    buf.add_mask(40, np.zeros((2, 2)))
    buf.add_state(40, state)
    assert buf.first_after(count).stamp == 40 and buf.first_after(buf.count) is None
    assert buf.get(10) is None                                          # evicted (size 3)
    assert buf.latest_before(40).stamp == 20 and buf.latest_before(20) is None


def test_frame_buffer_first_from_skips_a_mask_that_never_came():
    buf = FrameBuffer(size=4)
    state = MaskState(False, 'test', 0)
    for stamp in (10, 30, 40):                  # the mask of stamp 20 was dropped (best effort)
        buf.add_mask(stamp, np.zeros((2, 2)))
    buf.add_state(40, state)
    assert buf.first_from(20).stamp == 40       # 30 has no state yet
    buf.add_state(30, state)
    assert buf.first_from(20).stamp == 30 and buf.first_from(30).stamp == 30
    assert buf.first_from(41) is None
