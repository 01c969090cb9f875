"""The failure taxonomy (failures.py): one cause per failed trial, from the planner's cause code.

The codes come from where each failure is decided: the planner (test_planning, test_full_planner),
the episode loop and the in-process driver (here, on real episodes), the node (test_nodes).
"""
import math

import numpy as np
import pytest
import torch

from push_perception.geometry import mask_state
from push_planner.evaluation import failures
from push_planner.evaluation.metrics import TrialRecord, succeeded
from push_planner.evaluation.trials import TrialResult
from push_planner.evaluation.world_driver import WorldDriver
from push_planner.planning import causes
from push_planner.planning.episode_loop import PushReport, run_episode
from push_planner.planning.frames import Frame
from push_planner.planning.goal import Goal
from push_planner.planning.two_stage import OUTCOME_FAILED, OUTCOME_SUCCEEDED, PlannerConfig, TwoStagePlanner

from synthetic_masks import place, polygon_mask, top_camera  # noqa: E402

TARGET = (0.1, 0.0, 0.0)
MISSED = TrialRecord((0.0, 0.0, 0.0), TARGET, (0.0, 0.0, 0.0))          # 10 cm short
REACHED = TrialRecord((0.0, 0.0, 0.0), TARGET, (0.1, 0.01, math.radians(3)))
SQUARE = np.array([[-0.03, -0.03], [0.03, -0.03], [0.03, 0.03], [-0.03, 0.03]])


def _result(record, cause, claimed=False):
    return TrialResult(record, Goal(*TARGET), claimed, 'whatever the reason says', 1.0, cause=cause)


@pytest.mark.parametrize('code, claimed, cause', [
    (causes.CAUSE_STEP_LIMIT, False, failures.STEP_LIMIT),
    (causes.CAUSE_NONE, True, failures.FALSE_SUCCESS),           # the planner said it succeeded
    (causes.CAUSE_STEP_LIMIT, True, failures.FALSE_SUCCESS),     # a claim outranks any code
    (causes.CAUSE_TIPPED_OVER, False, failures.TIPPED),
    (causes.CAUSE_REJECTED_PUSH, False, failures.REJECTED_PUSH),
    (causes.CAUSE_OUT_OF_VIEW, False, failures.OUT_OF_VIEW),
    (causes.CAUSE_NO_CANDIDATE, False, failures.NO_CANDIDATE),
    (causes.CAUSE_TIMEOUT, False, failures.TIMEOUT),
    (causes.CAUSE_DISTURBED, False, failures.OTHER),
    (causes.CAUSE_GOAL_REFUSED, False, failures.OTHER),
    (causes.CAUSE_INTERNAL_ERROR, False, failures.OTHER),
    (causes.CAUSE_OTHER, False, failures.OTHER),
])
def test_every_failed_trial_gets_its_cause_from_the_code(code, claimed, cause):
    assert not succeeded(MISSED)
    assert failures.trial_cause(_result(MISSED, code, claimed), False) == cause


def test_a_trial_that_succeeded_on_ground_truth_has_no_cause():
    assert succeeded(REACHED)
    assert failures.trial_cause(_result(REACHED, causes.CAUSE_STEP_LIMIT), succeeded(REACHED)) is None


def test_cause_counts_have_every_cause():
    counts = failures.cause_counts([failures.TIMEOUT, None, failures.TIMEOUT, failures.OTHER])
    assert list(counts) == list(failures.CAUSES)
    assert counts[failures.TIMEOUT] == 2 and counts[failures.OTHER] == 1 and sum(counts.values()) == 3


# ---- codes from real episodes ------------------------------------------------------------------
class _ZeroFde(torch.nn.Module):
    def forward(self, feats):
        return torch.zeros(len(feats), 3)


class _Driver:
    """Answers every push with `report(start, end)`."""

    def __init__(self, report):
        self.report = report

    def push(self, start, end):
        return self.report(start, end)

    def stop(self):
        pass


class _Vcom:
    def reset(self, frame):
        return frame.state.vcom

    def update(self, before, after, start, end):
        return after.state.vcom


def _episode(report, goal=Goal(0.12, 0.0, 0.0), max_steps=None):
    """The episode loop on a square at the origin (stage 1 toward `goal`), the driver's reports
    from `report`: the trial cause of its end."""
    camera = top_camera()
    mask = polygon_mask(camera, place(SQUARE, 0.0, 0.0, 0.0))
    frame = Frame(mask, mask_state(mask, camera), 0)
    planner = TwoStagePlanner(None, _ZeroFde(), camera, PlannerConfig(candidate_source='uniform', candidates=20))
    result = run_episode(_Driver(lambda s, e: report(s, e, frame)), planner, _Vcom(), goal, frame,
                         max_steps=max_steps)
    trial = _result(MISSED, result.cause, result.outcome == OUTCOME_SUCCEEDED)
    return result, failures.trial_cause(trial, False)


def test_the_step_cap_of_the_episode_loop_is_a_step_limit():
    result, cause = _episode(lambda s, e, frame: PushReport(True, frame), max_steps=2)
    assert result.reason == 'episode step cap 2 reached' and result.pushes == 2
    assert result.cause == causes.CAUSE_STEP_LIMIT and cause == failures.STEP_LIMIT


def test_a_driver_problem_ends_the_episode_with_the_drivers_code():
    result, cause = _episode(lambda s, e, frame: PushReport(False, problem='push 1 rejected by the driver: no',
                                                             cause=causes.CAUSE_REJECTED_PUSH))
    assert result.outcome == OUTCOME_FAILED and result.reason.startswith('push 1 rejected')
    assert cause == failures.REJECTED_PUSH
    result, cause = _episode(lambda s, e, frame: PushReport(False, problem='something the driver knows no code for'))
    assert result.cause == causes.CAUSE_OTHER and cause == failures.OTHER


def test_a_frame_without_the_object_is_out_of_view():
    camera = top_camera()
    empty = np.zeros((camera.height, camera.width), np.uint8)
    lost = Frame(empty, mask_state(empty, camera), 1)
    result, cause = _episode(lambda s, e, frame: PushReport(True, lost))
    assert result.reason.startswith('lost the object') and cause == failures.OUT_OF_VIEW


def test_a_goal_outside_the_view_is_refused_and_counts_as_other():
    result, cause = _episode(lambda s, e, frame: PushReport(True, frame), goal=Goal(5.0, 0.0, 0.0))
    assert result.cause == causes.CAUSE_GOAL_REFUSED and cause == failures.OTHER


@pytest.fixture(scope='module')
def world():
    from push_sim.objects import ObjectSpec
    from push_sim.world import PushWorld
    w = PushWorld('fast')
    w.reset(ObjectSpec('box', 'polygon', 0.03, 0.3, 0.5, tuple(map(tuple, SQUARE)), pcom=(0.0, 0.0)), (0.0, 0.0, 0.0))
    yield w
    w.close()


def test_the_in_process_driver_tells_a_tipped_object_from_a_rejected_push(world):
    import pybullet as pb
    from push_perception.geometry import CameraModel
    driver = WorldDriver(world, CameraModel.from_dict(world.camera_info()))
    outside = driver.push(np.array([0.30, 0.0]), np.array([0.40, 0.0]))           # beyond the workspace
    assert not outside.executed and outside.cause == causes.CAUSE_REJECTED_PUSH
    position, _ = pb.getBasePositionAndOrientation(world.body, physicsClientId=world.client)
    pb.resetBasePositionAndOrientation(world.body, position, pb.getQuaternionFromEuler((math.pi / 2, 0.0, 0.0)),
                                       physicsClientId=world.client)               # on its side
    tipped = driver.push(np.array([-0.08, 0.0]), np.array([0.0, 0.0]))
    assert not tipped.executed and 'tipped over' in tipped.problem and tipped.cause == causes.CAUSE_TIPPED_OVER
