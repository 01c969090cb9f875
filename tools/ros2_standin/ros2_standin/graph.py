"""A short-lived hidden node for graph queries, and QoS chosen the way ros2cli chooses it."""
import contextlib
import os
import time

HIDDEN_NODE = f'_ros2cli_standin_{os.getpid()}'


@contextlib.contextmanager
def cli_node():
    import rclpy
    rclpy.init()
    node = rclpy.create_node(HIDDEN_NODE)
    try:
        yield node
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def spin_for(node, seconds: float) -> None:
    import rclpy
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=min(0.05, max(0.0, end - time.monotonic())))


def topic_types(node) -> dict[str, list[str]]:
    return {name: types for name, types in node.get_topic_names_and_types()}


def wait_for_topic_type(node, topic: str, timeout: float | None):
    """The type of `topic` once a publisher or subscriber announces it; None at the timeout."""
    start = time.monotonic()
    while timeout is None or time.monotonic() - start < timeout:
        types = topic_types(node).get(topic)
        if types:
            return types[0]
        spin_for(node, 0.1)
    return None


def subscriber_qos(node, topic: str):
    """Reliable/transient-local only if every publisher offers it, as ros2 topic echo does."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    qos = QoSProfile(depth=10)
    publishers = node.get_publishers_info_by_topic(topic)
    if publishers:
        if all(p.qos_profile.reliability == ReliabilityPolicy.RELIABLE for p in publishers):
            qos.reliability = ReliabilityPolicy.RELIABLE
        else:
            qos.reliability = ReliabilityPolicy.BEST_EFFORT
        if all(p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in publishers):
            qos.durability = DurabilityPolicy.TRANSIENT_LOCAL
    return qos
