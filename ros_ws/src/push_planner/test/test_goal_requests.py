"""Goal requests without ROS: repeats, the relative turn, tolerances, what the graph lacks; markers."""
import dataclasses
import math

import numpy as np
import pytest
from builtin_interfaces.msg import Time

from push_perception.geometry import MaskState
from push_planner.nodes.markers import decision_markers, moved_contour
from push_planner.planning.causes import CAUSE_NONE, CAUSE_STEP_LIMIT
from push_planner.planning.goal import Goal
from push_planner.planning.goal_requests import (FAILED, SUCCEEDED, GoalRequest, episode_config, is_repeat,
                                                 relative_goal, same_goal, waiting_for)
from push_planner.planning.tolerances import with_tolerances
from push_planner.planning.two_stage import Decision, PlannerConfig

SQUARE = np.array([[0.0, 0.0], [0.04, 0.0], [0.04, 0.04], [0.0, 0.04]])


def test_same_goal_within_1_mm_and_half_a_degree_as_directions():
    g = Goal(0.10, 0.05, math.radians(90))
    assert same_goal(g, Goal(0.1008, 0.0503, math.radians(90.4)))
    assert not same_goal(g, Goal(0.1015, 0.05, g.yaw))
    assert not same_goal(g, Goal(0.10, 0.05, math.radians(91)))
    assert same_goal(Goal(0, 0, math.radians(179.8)), Goal(0, 0, math.radians(-179.9)))


def test_a_topic_repeat_of_the_pursued_or_reached_goal_changes_nothing():
    pursued = GoalRequest(Goal(0.1, 0.0, 0.5))
    again = GoalRequest(Goal(0.1, 0.0, 0.5))
    assert is_repeat(again, pursued, None)
    assert not is_repeat(GoalRequest(Goal(0.1, 0.0, 0.5), 'action'), pursued, None)   # a new handle
    reached, failed = GoalRequest(Goal(0.1, 0.0, 0.5)), GoalRequest(Goal(0.1, 0.0, 0.5))
    reached.finish(SUCCEEDED, CAUSE_NONE, 'in the goal region')
    failed.finish(FAILED, CAUSE_STEP_LIMIT, 'step limit')
    assert is_repeat(again, None, reached) and reached.done.is_set()
    assert not is_repeat(again, None, failed)                                           # try again
    assert not is_repeat(GoalRequest(Goal(0.0, 0.1, 0.5)), pursued, reached)


def test_the_relative_turn_is_the_short_way_from_the_tracked_yaw():
    assert relative_goal(Goal(0.1, 0.2, math.radians(90)), math.radians(30)).yaw == pytest.approx(math.radians(60))
    turn = relative_goal(Goal(0, 0, math.radians(-170)), math.radians(400)).yaw
    assert math.degrees(turn) == pytest.approx(150.0)        # -170 - 400 = -570 = 150 (mod 360)


def test_tolerances_of_a_request_override_the_config_or_are_refused():
    config = PlannerConfig()
    same = episode_config(config, GoalRequest(Goal(0, 0, 0)))
    assert same.position_tolerance == config.position_tolerance
    tight = episode_config(config, GoalRequest(Goal(0, 0, 0), position_tolerance=0.03, yaw_tolerance=math.radians(5)))
    assert tight.position_tolerance == 0.03 and tight.orientation_tolerance_deg == pytest.approx(5.0)
    assert tight == with_tolerances(config, 0.03, 5.0)          # margins and short pushes as evaluate's
    assert tight.stop_margin_deg == pytest.approx(2.0) and tight.stage2_short_pushes == 2
    fine = episode_config(config, GoalRequest(Goal(0, 0, 0), position_tolerance=0.005))
    assert fine.stop_margin == pytest.approx(0.0015) and fine.orientation_tolerance_deg == config.orientation_tolerance_deg
    with pytest.raises(ValueError, match='tolerance'):
        episode_config(config, GoalRequest(Goal(0, 0, 0), position_tolerance=math.inf))


def test_waiting_for_names_what_is_missing():
    assert waiting_for(True, MaskState(True, '', 1), True) == []
    missing = waiting_for(False, None, False)
    assert [m.split(' (')[0] for m in missing] == ['a camera model', 'a mask with its object state', 'the PPE']
    assert waiting_for(True, MaskState(False, 'empty mask', 0), True) == ['a mask that shows the object (empty mask)']


def test_markers_of_a_decision():
    d = Decision(2, 1, np.array([-0.05, 0.0]), np.array([-0.01, 0.0]), 0.03, 0.2, False, False, 0, '',
                 subgoal=np.array([0.01, 0.0, math.pi / 2]), predicted=np.array([0.02, 0.0, 0.0]),
                 alternatives=np.array([[-0.05, 0.01, -0.01, 0.01], [0.0, -0.05, 0.0, -0.01]]))
    vcom = SQUARE.mean(axis=0)
    markers = decision_markers(Time(),
                               SQUARE + 0.1, SQUARE, vcom, d, np.array([0.02, 0.02])).markers
    goal, contour, subgoal, push, pcom, others, spread, predicted = markers
    assert all(m.header.frame_id == 'table' and m.ns == 'push' for m in markers)
    assert [m.id for m in markers] == [0, 1, 2, 3, 4, 5, 6, 7]
    assert predicted.type == predicted.LINE_STRIP and predicted.points[0].x == pytest.approx(SQUARE[0, 0] + 0.02)
    assert spread.action == spread.DELETE                  # no PCOM fit: no spread to show
    assert others.type == others.LINE_LIST and len(others.points) == 4 and others.color.a < push.color.a
    assert (others.points[2].y, others.points[3].y) == (-0.05, -0.01)     # the second alternative
    assert len(goal.points) == len(SQUARE) + 1 and goal.points[0] == goal.points[-1]   # closed outline
    assert (push.points[0].x, push.points[1].x) == (-0.05, -0.01)
    assert (pcom.pose.position.x, pcom.pose.position.y) == (0.02, 0.02)
    np.testing.assert_allclose(moved_contour(SQUARE, vcom, d.subgoal)[0], [0.05, 0.0], atol=1e-12)
    assert subgoal.action == subgoal.ADD
    fitted = dataclasses.replace(d, pcom=np.array([0.03, 0.01]), pcom_std=0.004)
    _, _, _, _, pcom, _, spread, _ = decision_markers(Time(), SQUARE + 0.1, SQUARE, vcom, fitted,
                                                   np.array([0.02, 0.02])).markers
    assert (pcom.pose.position.x, pcom.pose.position.y) == (0.03, 0.01)    # the PCOM planned with
    assert spread.type == spread.CYLINDER and spread.scale.x == pytest.approx(0.008)
    assert (spread.pose.position.x, spread.pose.position.y) == (0.03, 0.01)
    done = Decision(3, 1, None, None, 0.01, 0.01, False, True, 1, 'done')
    ended = decision_markers(goal.header.stamp, SQUARE, SQUARE, vcom, done, None).markers
    assert [m.action for m in ended[2:]] == [ended[2].DELETE] * 6
