"""The base of the nodes that a MultiThreadedExecutor spins (planner, sim, push_ur's driver).

Their publishers and subscriptions get no QoS-event handlers (rclpy's default ones log an
incompatible QoS or type). With rmw_fastrtps, a subscription's event in the wait set wakes it for
as long as a message waits to be taken, and the multi-threaded executor hands that message to a
pool thread and waits again at once: it spins until the thread has taken it, many times per
message. Every handler also costs Python work at each wake of the executor. `make bench`'s
idle_graph section measures what the graph costs at rest; `ros2 topic info --verbose` still shows
a QoS mismatch.
"""
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.node import Node


class ThreadedNode(Node):
    def create_subscription(self, *args, event_callbacks=None, **kwargs):
        return super().create_subscription(
            *args, event_callbacks=event_callbacks or SubscriptionEventCallbacks(use_default_callbacks=False),
            **kwargs)

    def create_publisher(self, *args, event_callbacks=None, **kwargs):
        return super().create_publisher(
            *args, event_callbacks=event_callbacks or PublisherEventCallbacks(use_default_callbacks=False),
            **kwargs)
