"""unexplained_motion: motion beyond what the last push can explain, with its reason."""
import numpy as np

from push_perception.geometry import MaskState
from push_planner.planning.surprise import unexplained_motion


def state(x, y, area=0.004, valid=True):
    return MaskState(valid, '', 1, np.array([x, y]), np.zeros(2), area)


def test_still_or_pushed_within_the_push_length_is_explained():
    assert unexplained_motion(state(0, 0), state(0.005, 0)) == ''
    assert unexplained_motion(state(0, 0), state(0.05, 0), push_length=0.045) == ''


def test_moving_without_a_push_is_reported_with_the_distance():
    reason = unexplained_motion(state(0, 0), state(0.03, 0.04))
    assert 'moved 5.0 cm without a push (at most 1.0 cm explained)' in reason


def test_moving_farther_than_the_push_is_reported():
    reason = unexplained_motion(state(0, 0), state(0.10, 0), push_length=0.04)
    assert 'moved 10.0 cm during a 4.0 cm push' in reason


def test_a_different_area_is_a_different_object_and_invalid_states_are_left_alone():
    assert 'area changed by 50 %' in unexplained_motion(state(0, 0), state(0, 0, area=0.006))
    assert unexplained_motion(state(0, 0, valid=False), state(1, 1)) == ''
