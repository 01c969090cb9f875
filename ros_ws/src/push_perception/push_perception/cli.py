"""Command lines of the entry points: the ROS arguments stripped, the rest parsed strictly."""
from __future__ import annotations

import argparse
import sys


def parse_strict(parser: argparse.ArgumentParser, argv: list[str] | None = None) -> argparse.Namespace:
    """`parser.parse_args` of `argv` (default sys.argv[1:]) without its `--ros-args ... [--]` part;
    an unknown option exits with argparse's code 2 and a message."""
    from rclpy.utilities import remove_ros_args
    argv = sys.argv[1:] if argv is None else list(argv)
    return parser.parse_args(remove_ros_args([parser.prog, *argv])[1:])
