"""Shared set-up of the ROS tests: how to start the sim from this checkout, rclpy contexts."""
import os
import pathlib
import sys

SRC = pathlib.Path(__file__).resolve().parents[2]


def sim_env() -> dict:
    """PYTHONPATH for `python -m push_sim.sim_node` from the source tree."""
    paths = [str(SRC / 'push_sim'), str(SRC / 'push_perception'), os.environ.get('PYTHONPATH', '')]
    return {'PYTHONPATH': os.pathsep.join(p for p in paths if p)}


def sim_command(*params: str) -> str:
    """The sim node as a command line with `name:=value` parameters."""
    args = ' '.join(f'-p {p}' for p in params)
    return f'{sys.executable} -m push_sim.sim_node --ros-args {args}'.strip()
