"""A short-lived hidden node for graph queries, and QoS chosen the way ros2cli chooses it."""
import contextlib
import os
import time

HIDDEN_NODE = f'_ros2cli_standin_{os.getpid()}'
QOS_RELIABILITY = ('system_default', 'reliable', 'best_effort')
QOS_DURABILITY = ('system_default', 'volatile', 'transient_local')


@contextlib.contextmanager
def cli_node(on_sigint=None):
    """The node; with `on_sigint`, Ctrl-C calls it (as a signal handler) and leaves rclpy up
    (rclpy's own handler would shut the context down, so that nothing could be sent after it)."""
    import signal

    import rclpy
    from rclpy.signals import SignalHandlerOptions
    if on_sigint is not None:
        signal.signal(signal.SIGINT, on_sigint)
        rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    else:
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


def is_hidden(name: str) -> bool:
    """ROS 2's rule: a name is hidden when any of its tokens starts with '_'."""
    return any(token.startswith('_') for token in name.split('/'))


def node_names(node, include_hidden: bool = False) -> list[str]:
    """Full names (`/ns/name`) of the nodes in the graph, sorted."""
    names = {namespace.rstrip('/') + '/' + name
             for name, namespace in node.get_node_names_and_namespaces()}
    return sorted(n for n in names if include_hidden or not is_hidden(n))


def absolute_name(name: str) -> str:
    return name if name.startswith('/') else '/' + name


def wait_for_node(node, name: str, timeout: float) -> bool:
    """True once node `name` is in the graph; False after `timeout` seconds (there is no daemon)."""
    deadline = time.monotonic() + timeout
    while absolute_name(name) not in node_names(node, include_hidden=True):
        if time.monotonic() > deadline:
            return False
        spin_for(node, 0.1)
    return True


def call_service(node, srv_type, name: str, request, timeout: float | None = None):
    """The response of one call to service `name`; TimeoutError when no server or no answer."""
    import rclpy
    client = node.create_client(srv_type, name)
    try:
        if not client.wait_for_service(timeout_sec=timeout):
            raise TimeoutError(f"service '{name}' is not available")
        future = client.call_async(request)
        rclpy.spin_until_future_complete(node, future, timeout_sec=timeout)
        if not future.done():
            raise TimeoutError(f"no response from service '{name}'")
        return future.result()
    finally:
        node.destroy_client(client)


def wait_for_topic_type(node, topic: str, timeout: float | None):
    """The type of `topic` once a publisher or subscriber announces it; None at the timeout."""
    start = time.monotonic()
    while timeout is None or time.monotonic() - start < timeout:
        types = topic_types(node).get(topic)
        if types:
            return types[0]
        spin_for(node, 0.1)
    return None


def add_qos_arguments(parser, default_reliability: str, default_durability: str) -> None:
    """ros2cli's `--qos-depth`, `--qos-reliability` and `--qos-durability`."""
    parser.add_argument('--qos-depth', type=int, default=None, help='Queue size (default 10)')
    parser.add_argument('--qos-reliability', choices=QOS_RELIABILITY, default=None,
                        help=f'Quality of service reliability setting (default {default_reliability})')
    parser.add_argument('--qos-durability', choices=QOS_DURABILITY, default=None,
                        help=f'Quality of service durability setting (default {default_durability})')


def apply_qos_arguments(qos, args):
    """`qos` with the policies given on the command line replacing its own."""
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
    if args.qos_depth is not None:
        qos.depth = args.qos_depth
    if args.qos_reliability is not None:
        qos.reliability = ReliabilityPolicy.get_from_short_key(args.qos_reliability)
    if args.qos_durability is not None:
        qos.durability = DurabilityPolicy.get_from_short_key(args.qos_durability)
    return qos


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
