"""ThreadedNode: its publishers and subscriptions carry no QoS-event handlers unless asked for
(bench_idle_graph measures what that saves a multi-threaded node at rest)."""
import rclpy
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from std_msgs.msg import String

from push_perception.qos import RELIABLE
from push_perception.threaded_node import ThreadedNode


def _handlers(make_node) -> tuple[int, int, int]:
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=127)
    try:
        node = make_node(context)
        sub = node.create_subscription(String, 'a', lambda _m: None, RELIABLE)
        pub = node.create_publisher(String, 'a', RELIABLE)
        asked = node.create_subscription(String, 'b', lambda _m: None, RELIABLE,
                                         event_callbacks=SubscriptionEventCallbacks(matched=print))
        counts = len(sub.event_handlers), len(pub.event_handlers), len(asked.event_handlers)
        node.destroy_node()
        return counts
    finally:
        rclpy.shutdown(context=context)


def test_threaded_node_entities_have_no_default_event_handlers():
    subs, pubs, asked = _handlers(lambda ctx: ThreadedNode('threaded', context=ctx))
    assert (subs, pubs) == (0, 0) and asked >= 1


def test_a_plain_node_has_them():
    """The comparison that makes the test above mean something: rclpy adds them by default."""
    subs, pubs, _ = _handlers(lambda ctx: Node('plain', context=ctx))
    assert subs > 0 and pubs > 0
