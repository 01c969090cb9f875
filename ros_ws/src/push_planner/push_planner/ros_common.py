"""What the planner package's nodes share: QoS profiles, parameters, stamps and model paths."""
from __future__ import annotations

import os
import pathlib
import sys

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL,
                     reliability=ReliabilityPolicy.RELIABLE)
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


def models_dir() -> pathlib.Path:
    """$PUSH_MODELS_DIR, else <repository>/models found from this file (source or symlink install)."""
    env = os.environ.get('PUSH_MODELS_DIR')
    if env:
        return pathlib.Path(env)
    return pathlib.Path(__file__).resolve().parents[4] / 'models'


def default_model_path(name: str) -> str:
    return str(models_dir() / name)


def stamp_ns(stamp) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def param(node: Node, name: str, default, description: str):
    """Declare a parameter with its description and return its value."""
    return node.declare_parameter(name, default, ParameterDescriptor(description=description)).value


def run_node(make_node, name: str, args=None) -> None:
    """A node's main(): init, construct (a bad model file or parameter ends it with exit code 1 and
    the reason), spin until Ctrl-C or shutdown, then clean up."""
    import rclpy
    from rclpy.executors import ExternalShutdownException

    from push_planner.weights import WeightsError
    rclpy.init(args=args)
    try:
        node = make_node()
    except (WeightsError, ValueError) as err:
        print(f'[{name}] cannot start: {err}', file=sys.stderr)
        rclpy.try_shutdown()
        sys.exit(1)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
