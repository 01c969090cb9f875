"""parse_strict: ROS arguments stripped, everything else parsed strictly."""
import argparse

import pytest

from push_perception.cli import parse_strict


def _parser():
    parser = argparse.ArgumentParser(prog='tool')
    parser.add_argument('--record', default='')
    parser.add_argument('--sim-args', nargs='*', default=[])
    return parser


def test_ros_arguments_are_stripped():
    args = parse_strict(_parser(), ['--record', 'x', '--ros-args', '-p', 'a:=1', '-r', '__ns:=/n', '--'])
    assert args.record == 'x'


def test_arguments_after_the_ros_args_terminator_are_parsed():
    args = parse_strict(_parser(), ['--ros-args', '-p', 'a:=1', '--', '--record', 'y'])
    assert args.record == 'y'


def test_an_unknown_option_exits_2_with_its_name(capsys):
    with pytest.raises(SystemExit) as exit_info:
        parse_strict(_parser(), ['--recrod', 'x', '--ros-args', '-p', 'a:=1'])
    assert exit_info.value.code == 2
    assert 'unrecognized arguments: --recrod x' in capsys.readouterr().err


def test_name_value_pairs_before_the_ros_args_are_the_programs():
    args = parse_strict(_parser(), ['--sim-args', 'mode:=fast', 'object:=arrow', '--ros-args', '-p', 'a:=1'])
    assert args.sim_args == ['mode:=fast', 'object:=arrow']
    assert parse_strict(_parser(), ['--sim-args', 'mode:=fast']).sim_args == ['mode:=fast']
