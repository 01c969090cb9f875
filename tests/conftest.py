"""Shared fixtures of the cross-package tests."""
import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent))


@pytest.fixture
def ros_node(request):
    """A node in its own rclpy context on the test's ROS domain (marker `domain(N)`)."""
    import rclpy
    marker = request.node.get_closest_marker('domain')
    domain_id = marker.args[0] if marker else 0
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    node = rclpy.create_node(f'test_{request.node.name[:40]}'.replace('[', '_').replace(']', '_')
                             .replace('-', '_'), context=context)
    yield node
    node.destroy_node()
    context.try_shutdown()


def spin_until(node, predicate, timeout: float) -> bool:
    """Spin `node` until `predicate()` is true or `timeout` seconds pass."""
    import time
    import rclpy
    executor = rclpy.executors.SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    deadline = time.monotonic() + timeout
    try:
        while time.monotonic() < deadline:
            if predicate():
                return True
            executor.spin_once(timeout_sec=0.05)
        return predicate()
    finally:
        executor.remove_node(node)
