"""command_gate: which commands a driver refuses before moving anything, and the reason given."""
import pytest

from push_perception.command_gate import FUTURE_TOLERANCE, check_command

S = 1_000_000_000
NOW, RESET = 100 * S, 90 * S


def verdict(frame='table', stamp=NOW - S // 10, now=NOW, reset=RESET, max_age=5.0):
    return check_command(frame, stamp, now, reset, max_age)


def test_a_fresh_command_in_table_runs():
    v = verdict()
    assert v.reason == '' and not v.world_reset


@pytest.mark.parametrize('frame', ['map', '', 'Table'])
def test_other_frames_are_refused(frame):
    assert f"frame '{frame}' is not 'table'" in verdict(frame=frame).reason


@pytest.mark.parametrize('stamp', [0, -5])
def test_unstamped_commands_are_refused(stamp):
    assert 'unstamped' in verdict(stamp=stamp).reason


def test_stamped_before_the_last_reset_is_refused_and_flagged():
    v = verdict(stamp=RESET - S // 2)
    assert v.world_reset and 'stamped 0.500 s before the last reset' in v.reason
    assert not verdict(stamp=RESET + 1).world_reset


def test_future_stamps_beyond_the_tolerance_are_refused():
    assert verdict(stamp=NOW + int(0.9 * FUTURE_TOLERANCE * S)).reason == ''
    assert 'in the future' in verdict(stamp=NOW + int(2 * FUTURE_TOLERANCE * S)).reason


def test_old_commands_are_refused_unless_the_age_limit_is_off():
    old = NOW - 7 * S
    assert 'stale: stamped 7.000 s ago, max_command_age is 5.0 s' == verdict(stamp=old, reset=0).reason
    assert verdict(stamp=old, reset=0, max_age=0.0).reason == ''
