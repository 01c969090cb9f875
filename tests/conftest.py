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


def true_pose(node, timeout: float = 20.0, spin=spin_until) -> tuple[float, float, float]:
    """The object's true (centroid x, centroid y, yaw) in `table`, from the sim's /sim/ground_truth
    (`spin(node, predicate, timeout)` spins the node meanwhile)."""
    import math
    from push_msgs.srv import GetGroundTruth
    client = node.create_client(GetGroundTruth, '/sim/ground_truth')
    try:
        assert client.wait_for_service(timeout_sec=timeout), '/sim/ground_truth not available'
        future = client.call_async(GetGroundTruth.Request())
        assert spin(node, future.done, timeout), '/sim/ground_truth did not answer'
        gt = future.result()
    finally:
        node.destroy_client(client)
    assert gt.success
    q = gt.pose.orientation
    return gt.centroid.x, gt.centroid.y, 2 * math.atan2(q.z, q.w)
