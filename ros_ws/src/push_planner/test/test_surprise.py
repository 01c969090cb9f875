"""unexplained_motion: motion beyond what the last push can explain, with its reason."""
import math

import numpy as np

from push_perception.geometry import MaskState, mask_state
from push_planner.planning.surprise import MOVE_TOLERANCE, measured_turn, unexplained_motion
from synthetic_masks import place, polygon_mask, top_camera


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


J_HOOK = np.array([[-0.05, -0.04], [0.03, -0.04], [0.03, 0.05], [0.0, 0.05], [0.0, -0.01], [-0.05, -0.01]])


def test_a_push_that_turns_the_object_explains_the_swing_of_its_vcom():
    # A hook spun 50 deg about the corner it is pushed at, which moves 2 cm: its VCOM moves farther
    # than the 4.5 cm push.
    camera = top_camera()
    theta, pivot, shift = math.radians(50), np.array([0.03, 0.05]), np.array([0.02, 0.0])
    R = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    mask_before = polygon_mask(camera, place(J_HOOK, 0.0, 0.0, 0.0))
    mask_after = polygon_mask(camera, place(J_HOOK, *(pivot - R @ pivot + shift), theta))
    before, after = mask_state(mask_before, camera), mask_state(mask_after, camera)
    assert np.linalg.norm(after.vcom - before.vcom) > 0.045 + MOVE_TOLERANCE
    assert 'during a 4.5 cm push (at most 5.5 cm' in unexplained_motion(before, after, 0.045)
    turn = measured_turn(mask_before, mask_after, camera)
    assert abs(math.degrees(turn) - 50) < 2
    assert unexplained_motion(before, after, 0.045, turn=turn) == ''
    # The swing is bounded by the object's radius: a jump across the table stays unexplained.
    far = mask_state(polygon_mask(camera, place(J_HOOK, 0.15, 0.0, theta)), camera)
    assert 'during a 4.5 cm push that turned it 50 deg' in unexplained_motion(before, far, 0.045, turn=turn)


def test_masks_of_different_objects_measure_no_turn():
    camera = top_camera()
    square = np.array([[-0.03, -0.03], [0.03, -0.03], [0.03, 0.03], [-0.03, 0.03]])
    assert measured_turn(polygon_mask(camera, place(J_HOOK, 0, 0, 0)),
                         polygon_mask(camera, place(square, 0, 0, 0.7)), camera) == 0.0
