"""What the planner package's nodes share: parameters and the node main()."""
from __future__ import annotations

import sys

from rclpy.node import Node

from push_perception.params import declare


def param(node: Node, name: str, default, description: str, read_only: bool = False):
    """Declare a parameter with its description and return its value (an integer given for a
    double is taken; another type is refused with a logged reason and the default kept); a
    read-only one cannot be set at run time (`ros2 param set` says so)."""
    return declare(node, name, default, description, read_only)


def run_node(make_node, name: str, args=None, make_executor=None) -> None:
    """A node's main(): init, construct (a bad model file or parameter ends it with exit code 1 and
    the reason), spin (on make_executor() if given) until Ctrl-C or shutdown, then clean up."""
    import rclpy

    from push_perception.spin import spin_until_shutdown
    from push_planner.models.weights import WeightsError
    rclpy.init(args=args)
    try:
        node = make_node()
    except (WeightsError, ValueError) as err:
        print(f'[{name}] cannot start: {err}', file=sys.stderr)
        rclpy.try_shutdown()
        sys.exit(1)
    spin_until_shutdown(node, make_executor() if make_executor else None)
