"""The push_ur driver's segment checks and its execution watch (no ROS)."""
import math

import numpy as np
import pytest

from push_ur.command_checks import (ExecutionWatch, SpeedRange, check_segment, check_start_clear,
                                    distance_to_contour, inside_contour)

SPEEDS = SpeedRange(default=0.05, low=0.005, high=0.2)
SQUARE = np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.0, 0.1]])     # CCW, 10 cm


def test_good_segment_and_default_speed():
    assert check_segment((0.0, 0.0), (0.1, 0.0), 0.0, SPEEDS) == ('', 0.05)
    assert check_segment((0.0, 0.0), (0.1, 0.0), 0.02, SPEEDS) == ('', 0.02)


@pytest.mark.parametrize('start, end', [((math.nan, 0.0), (0.1, 0.0)), ((0.0, 0.0), (0.1, math.inf))])
def test_nan_or_infinite(start, end):
    reason, _ = check_segment(start, end, 0.0, SPEEDS)
    assert reason.startswith('NaN or infinite coordinate')


def test_zero_length():
    reason, _ = check_segment((0.1, 0.1), (0.1, 0.1005), 0.0, SPEEDS)
    assert reason == 'zero length segment (0.50 mm < 1 mm)'


@pytest.mark.parametrize('start, end, name', [((0.0, 0.3), (0.0, 0.36), 'end'),
                                              ((-0.351, 0.0), (0.0, 0.0), 'start')])
def test_outside_workspace(start, end, name):
    reason, _ = check_segment(start, end, 0.0, SPEEDS)
    assert reason.startswith(f'{name} (') and 'outside the workspace |x|, |y| <= 0.35 m' in reason


@pytest.mark.parametrize('speed', [0.001, 0.3, -0.05, math.nan])
def test_speed_outside_range(speed):
    reason, _ = check_segment((0.0, 0.0), (0.1, 0.0), speed, SPEEDS)
    assert 'speed' in reason and ('outside [0.005, 0.2] m/s' in reason or 'not finite' in reason)


def test_speed_range_itself():
    assert SPEEDS.problem() == ''
    assert 'low <= default <= high' in SpeedRange(0.3, 0.005, 0.2).problem()


def test_contour_distance_and_inside():
    assert distance_to_contour((0.05, -0.02), SQUARE) == pytest.approx(0.02)
    assert distance_to_contour((0.13, 0.14), SQUARE) == pytest.approx(0.05)
    assert inside_contour((0.05, 0.05), SQUARE) and not inside_contour((0.15, 0.05), SQUARE)


def test_start_on_the_object():
    reason = check_start_clear((0.05, 0.05), SQUARE, radius=0.005)
    assert reason == 'start point (0.050, 0.050) on the object (the pusher needs 6 mm clearance)'


def test_start_too_close_to_the_object():
    reason = check_start_clear((0.05, -0.004), SQUARE, radius=0.005)
    assert reason == ('start point (0.050, -0.004) 4.0 mm from the object '
                      '(the pusher needs 6 mm clearance)')
    assert check_start_clear((0.05, -0.0065), SQUARE, radius=0.005) == ''


def test_no_contour_no_refusal():
    assert check_start_clear((0.0, 0.0), np.zeros((0, 2))) == ''


def test_watch_times_out_in_scaled_time():
    watch = ExecutionWatch(now=0.0, duration=4.0, margin=1.0, hold_timeout=10.0)
    assert watch.check(4.9) == ''
    assert watch.check(5.1).startswith('controller did not answer within 5.0 s')
    slow = ExecutionWatch(now=0.0, duration=4.0, margin=1.0, hold_timeout=10.0, scaling=0.5)
    assert slow.check(9.9) == '' and slow.check(10.1) != ''      # half speed: twice as long


def test_watch_speed_scaling_hold():
    watch = ExecutionWatch(now=0.0, duration=4.0, margin=1.0, hold_timeout=3.0)
    watch.scaling(0.0, 1.0)
    assert watch.check(3.9) == ''
    watch.scaling(0.0, 4.0)                   # still 0: the hold started at 1.0
    assert watch.check(4.1).startswith('speed scaling at 0 for 3.1 s (speed_scaling_timeout 3.0 s)')
    resumed = ExecutionWatch(now=0.0, duration=4.0, margin=1.0, hold_timeout=3.0)
    resumed.scaling(0.0, 1.0)
    resumed.scaling(1.0, 3.0)
    assert resumed.check(5.9) == ''           # 2 s held: progress 3.9 s of 5
    assert resumed.check(7.1).startswith('controller did not answer')


def test_watch_program_stopped():
    watch = ExecutionWatch(now=0.0, duration=4.0, margin=1.0, hold_timeout=3.0)
    watch.program_stopped('program stopped')
    watch.program_stopped('later reason')
    assert watch.check(0.1) == 'program stopped'
