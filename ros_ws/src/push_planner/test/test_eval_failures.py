"""The failure taxonomy (failures.py): one cause per failed trial, from crafted TrialResults."""
import math
import pathlib

import pytest

from push_planner.evaluation import failures
from push_planner.evaluation.failures import _PHRASES
from push_planner.evaluation.metrics import TrialRecord, succeeded
from push_planner.evaluation.trials import TrialResult
from push_planner.planning.goal import Goal

PACKAGE = pathlib.Path(__file__).resolve().parents[1] / 'push_planner'
TARGET = (0.1, 0.0, 0.0)
MISSED = TrialRecord((0.0, 0.0, 0.0), TARGET, (0.0, 0.0, 0.0))          # 10 cm short
REACHED = TrialRecord((0.0, 0.0, 0.0), TARGET, (0.1, 0.01, math.radians(3)))


def _result(record, reason, claimed=False):
    return TrialResult(record, Goal(*TARGET), claimed, reason, 1.0)


@pytest.mark.parametrize('reason, claimed, cause', [
    ('stage 2 step limit 26 reached: position error 3.1 cm, orientation error 14.0 deg', False,
     failures.STEP_LIMIT),
    ('episode step cap 57 reached', False, failures.STEP_LIMIT),
    ('in the goal region after 12 pushes', True, failures.FALSE_SUCCESS),
    ('push rejected: start point (0.012, 0.030) inside the object', False, failures.REJECTED_PUSH),
    ('push 7 rejected by the driver: end point outside the workspace', False, failures.REJECTED_PUSH),
    ('push 7 failed by the driver: no IK solution', False, failures.REJECTED_PUSH),
    ('push rejected: the object has tipped over (88 deg from upright): it is no longer a planar '
     'pushing problem', False, failures.TIPPED),
    ('lost the object: no object pixels in the mask', False, failures.OUT_OF_VIEW),
    ('stage 1: no push toward the goal fits the workspace', False, failures.NO_CANDIDATE),
    ('stage 2: stage 1 step limit 30 reached at 3.0 cm; none of 500 cap candidates touches the '
     'object inside the workspace', False, failures.NO_CANDIDATE),
    ('stage 2: no candidate keeps the object in view', False, failures.NO_CANDIDATE),
    ('no PushResult for push 3 within 5.0 s', False, failures.TIMEOUT),
    ('no mask after push 3 within 2.0 s', False, failures.TIMEOUT),
    ('goal yaw is NaN', False, failures.OTHER),
    ('goal (0.240, 0.100) would put the object (radius 6.0 cm) outside the camera view', False,
     failures.OTHER),
])
def test_every_failed_trial_gets_its_cause(reason, claimed, cause):
    assert not succeeded(MISSED)
    assert failures.trial_cause(_result(MISSED, reason, claimed), False) == cause


def test_a_trial_that_succeeded_on_ground_truth_has_no_cause():
    assert succeeded(REACHED)
    result = _result(REACHED, 'stage 2 step limit 26 reached: ...')
    assert failures.trial_cause(result, succeeded(REACHED)) is None


def test_cause_counts_have_every_cause():
    counts = failures.cause_counts([failures.TIMEOUT, None, failures.TIMEOUT, failures.OTHER])
    assert list(counts) == list(failures.CAUSES)
    assert counts[failures.TIMEOUT] == 2 and counts[failures.OTHER] == 1 and sum(counts.values()) == 3


def test_the_phrases_are_still_what_the_planner_and_drivers_write():
    """Every phrase the taxonomy looks for occurs in the code that writes the reasons, so a
    reworded reason fails here instead of turning into 'other'."""
    files = [p for sub in ('planning', 'nodes', 'evaluation') for p in (PACKAGE / sub).glob('*.py')
             if p.name != 'failures.py'] + [PACKAGE.parents[1] / 'push_sim' / 'push_sim' / 'world.py']
    source = '\n'.join(p.read_text() for p in files).lower()
    missing = [p for _, phrases in _PHRASES for p in phrases if p not in source]
    assert not missing
