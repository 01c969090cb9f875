"""`ros2 run push_planner record`: every matching topic into a rosbag2 directory (MCAP storage).

    ros2 run push_planner record                         # -> bags/push_<date>_<time>
    ros2 run push_planner record -o out/episode --topics '/push/*' /joint_states

Topics are found while it runs (a node started later is recorded from its first message on),
subscribed with the QoS their publishers offer (latched ones too), and written as they arrive, in
their serialized form (`raw=True`: nothing is converted). Ctrl-C (SIGINT) closes the bag and
writes its metadata.yaml (further signals are ignored until it is closed); the summary line gives each topic's message count.
"""
from __future__ import annotations

import argparse
import datetime
import fnmatch
import sys
from functools import partial

import rclpy
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy)

from push_perception.cli import parse_strict
from push_perception.spin import spin_until_stopped, stop_on_signals
from push_planner.recording.bag import BagWriter, Topic
from push_planner.recording.msgdefs import message_class

DEFAULT_TOPICS = ('/push/*', '/joint_states', '/sim/object_pose', '/sim/scene_image')
DEPTH = 1000


def wanted(topic: str, patterns) -> bool:
    return any(fnmatch.fnmatchcase(topic, p) for p in patterns)


def subscription_qos(offered: list[QoSProfile]) -> QoSProfile:
    """A QoS that matches every offering publisher: reliable and latched only if they all are."""
    reliable = all(q.reliability == ReliabilityPolicy.RELIABLE for q in offered)
    latched = all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=DEPTH,
                      reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def _duration(d) -> dict:
    ns = d.nanoseconds
    return {'sec': ns // 10**9, 'nsec': ns % 10**9}


def qos_yaml(offered: list[QoSProfile]) -> str:
    """rosbag2's offered_qos_profiles text for the publishers' profiles."""
    import yaml
    return yaml.safe_dump([{
        'history': int(q.history), 'depth': int(q.depth), 'reliability': int(q.reliability),
        'durability': int(q.durability), 'deadline': _duration(q.deadline),
        'lifespan': _duration(q.lifespan), 'liveliness': int(q.liveliness),
        'liveliness_lease_duration': _duration(q.liveliness_lease_duration),
        'avoid_ros_namespace_conventions': bool(q.avoid_ros_namespace_conventions)}
        for q in offered], sort_keys=False)


class Recorder(Node):
    """Subscribes to every topic matching `patterns` as it appears and writes it to `bag`."""

    def __init__(self, bag: BagWriter, patterns=DEFAULT_TOPICS, discovery_period: float = 0.2):
        super().__init__('recorder')
        self.bag = bag
        self._patterns = tuple(patterns)
        self._recorded: dict[str, object] = {}
        self.create_timer(discovery_period, self._discover)
        self._discover()

    def _discover(self) -> None:
        for name, types in self.get_topic_names_and_types():
            if name in self._recorded or not wanted(name, self._patterns):
                continue
            offered = [info.qos_profile for info in self.get_publishers_info_by_topic(name)]
            if not offered:
                continue                        # only a subscriber so far: nothing to record yet
            if len(types) != 1:
                self.get_logger().warning(f'{name}: skipped, it has several types {types}')
                self._recorded[name] = None
                continue
            try:
                cls = message_class(types[0])
                self.bag.add_topic(Topic(name, types[0], qos_yaml(offered)))
            except (ImportError, AttributeError, ValueError, OSError) as error:
                self.get_logger().error(f'{name}: cannot record {types[0]}: {error}')
                self._recorded[name] = None
                continue
            self._recorded[name] = self.create_subscription(
                cls, name, partial(self._on_message, name), subscription_qos(offered), raw=True)
            self.get_logger().info(f'recording {name} ({types[0]})')

    def _on_message(self, topic: str, data: bytes) -> None:
        self.bag.write(topic, data, self.get_clock().now().nanoseconds)


def default_bag_dir() -> str:
    return datetime.datetime.now().strftime('bags/push_%Y%m%d_%H%M%S')


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog='record', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('-o', '--output', default=None, help='new bag directory (default bags/push_<time>)')
    parser.add_argument('--topics', nargs='+', default=list(DEFAULT_TOPICS), metavar='PATTERN',
                        help='topic names or shell patterns (default: %(default)s)')
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parse_strict(parser, argv)
    try:
        bag = BagWriter(args.output or default_bag_dir())
    except FileExistsError as error:
        print(f'record: {error}', file=sys.stderr)
        return 1
    # Its own handlers, not rclpy's: a second SIGINT (or a SIGTERM) while the last chunk is
    # compressed, say, must not leave a bag without its summary.
    stop = stop_on_signals()
    rclpy.init(args=['record', *argv], signal_handler_options=SignalHandlerOptions.NO)
    node = Recorder(bag, args.topics)
    try:
        spin_until_stopped(node, stop)
    finally:
        bag.close()
        counts = ', '.join(f'{t} {n}' for t, n in sorted(bag.counts.items())) or 'no messages'
        print(f'record: wrote {bag.path} ({counts})', flush=True)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
