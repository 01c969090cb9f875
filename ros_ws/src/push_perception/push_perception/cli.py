"""Command lines of the entry points: the ROS arguments stripped, the rest parsed strictly."""
from __future__ import annotations

import argparse
import sys


def parse_strict(parser: argparse.ArgumentParser, argv: list[str] | None = None) -> argparse.Namespace:
    """`parser.parse_args` of `argv` (default sys.argv[1:]) without its `--ros-args ... [--]` part;
    an unknown option exits with argparse's code 2 and a message.

    Only what follows the first `--ros-args` goes through rclpy's remove_ros_args: before it,
    `name:=value` is the program's own (bringup's `--sim-args mode:=fast`), not a legacy remap.
    """
    from rclpy.utilities import remove_ros_args
    argv = sys.argv[1:] if argv is None else list(argv)
    if '--ros-args' in argv:
        start = argv.index('--ros-args')
        argv = argv[:start] + remove_ros_args([parser.prog, *argv[start:]])[1:]
    return parser.parse_args(argv)
