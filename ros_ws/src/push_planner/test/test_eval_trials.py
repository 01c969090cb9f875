"""Trial sampling: seeds, reproducibility, poses inside the workspace, goal conversion."""
import math

import numpy as np
import pytest

from push_planner.evaluation.metrics import pose_errors
from push_planner.evaluation.trials import (centroid_pose, footprint_radius, frame_pose, make_trials,
                                 planner_goal, sample_trial, trial_seed)
from push_sim.objects import library_path, load_objects

SPECS = load_objects(library_path('novel'))


def test_trial_seeds_are_reproducible_and_distinct():
    assert trial_seed(0, 1, 2) == trial_seed(0, 1, 2)
    seeds = {trial_seed(s, k, i) for s in range(3) for k in range(4) for i in range(100)}
    assert len(seeds) == 3 * 4 * 100


def test_trials_are_reproducible_and_independent_of_the_count():
    a = make_trials(SPECS, 5, 7)
    b = make_trials(SPECS, 3, 7)
    assert [t for t in a if t.index < 3] == b
    assert make_trials(SPECS, 3, 8) != b
    assert [t.object_name for t in b] == [s.name for s in SPECS for _ in range(3)]


def test_poses_keep_the_object_in_the_workspace_and_leave_the_goal_region():
    for k, spec in enumerate(SPECS):
        r = footprint_radius(spec)
        for i in range(40):
            t = sample_trial(spec, k, i, 0)
            start = centroid_pose(spec, t.initial)
            for pose in (start, t.target):
                assert max(abs(pose[0]), abs(pose[1])) <= 0.25 - r + 1e-12
            pos, yaw = pose_errors(start, t.target)
            assert pos > 0.05 or yaw > math.radians(10)


def test_frame_and_centroid_poses_round_trip_and_goal_is_relative():
    spec = SPECS[0]
    pose = (0.05, -0.1, 2.5)
    c = centroid_pose(spec, pose)
    np.testing.assert_allclose(frame_pose(spec, c), pose, atol=1e-12)
    t = sample_trial(spec, 0, 0, 0)
    g = planner_goal(t, true_yaw=t.target[2] - 0.3 + 2 * math.pi)
    assert (g.x, g.y) == (t.target[0], t.target[1]) and g.yaw == pytest.approx(0.3)


def test_the_oracle_pcom_methods_plan_with_the_true_pcom_as_given():
    """`full` refines its PCOM by the fit; with the true PCOM (`oracle-pcom`) it must not, not
    even when an ablation's override asks for the fit."""
    from push_planner.evaluation.methods import METHODS, method_config
    assert method_config(METHODS['full']).pcom_fit and method_config(METHODS['no-ppe']).pcom_fit
    assert not method_config(METHODS['oracle-pcom']).pcom_fit
    assert not method_config(METHODS['oracle-pcom'], overrides={'pcom_fit': True}).pcom_fit
    assert method_config(METHODS['random'], 100, 7).candidate_source == 'uniform'
