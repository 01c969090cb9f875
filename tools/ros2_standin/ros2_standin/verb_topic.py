"""`ros2 topic list | echo | pub | info | hz`."""
import math
import sys
import time

import yaml

from ros2_standin import graph, msg_yaml

HELP = 'Various topic related sub-commands'
ACK_TIMEOUT = 5.0      # s: `pub` waits at most this long for reliable readers to acknowledge


def add_arguments(parser) -> None:
    verbs = parser.add_subparsers(dest='verb', metavar='Commands', required=True)

    p = verbs.add_parser('list', help='Output a list of available topics')
    p.add_argument('-t', '--show-types', action='store_true', help='Additionally show the topic type')
    p.add_argument('--spin-time', type=float, default=1.0, help='Seconds to wait for discovery')
    p.set_defaults(main=_list)

    p = verbs.add_parser('echo', help='Output messages from a topic')
    p.add_argument('topic_name')
    p.add_argument('message_type', nargs='?', help='Type of the message (e.g. std_msgs/msg/String)')
    p.add_argument('--once', action='store_true', help='Print the first message received and exit')
    p.add_argument('--field', help='Echo a selected field of a message (e.g. pose.position)')
    p.add_argument('-f', '--full-length', action='store_true', help='Do not truncate long arrays')
    p.add_argument('--truncate-length', type=int, default=msg_yaml.TRUNCATE_LENGTH)
    graph.add_qos_arguments(p, 'matched to the publishers', 'matched to the publishers')
    p.set_defaults(main=_echo)

    p = verbs.add_parser('pub', help='Publish a message to a topic')
    p.add_argument('topic_name')
    p.add_argument('message_type')
    p.add_argument('values', nargs='?', default='{}', help='Values to fill the message with, in YAML')
    p.add_argument('-r', '--rate', type=float, default=1.0, help='Publishing rate in Hz (default 1)')
    group = p.add_mutually_exclusive_group()
    group.add_argument('-1', '--once', action='store_true', help='Publish one message and exit')
    group.add_argument('-t', '--times', type=int, default=0, help='Publish this many messages and exit')
    p.add_argument('-w', '--wait-matching-subscriptions', type=int, default=None,
                   help='Wait for this many matching subscriptions (default 1 with --once/--times)')
    p.add_argument('--keep-alive', type=float, default=0.1,
                   help='Seconds to keep the publisher alive after the last message')
    graph.add_qos_arguments(p, 'reliable', 'volatile')
    p.set_defaults(main=_pub)

    p = verbs.add_parser('info', help='Print information about a topic')
    p.add_argument('topic_name')
    p.add_argument('--spin-time', type=float, default=3.0, help='Longest wait for discovery')
    p.set_defaults(main=_info)

    p = verbs.add_parser('hz', help='Print the average publishing rate')
    p.add_argument('topic_name')
    p.add_argument('--window', '-w', type=int, default=10000, help='Window size for the average')
    p.set_defaults(main=_hz)


def _list(args) -> int:
    with graph.cli_node() as node:
        graph.spin_for(node, args.spin_time)
        for name, types in sorted(graph.topic_types(node).items()):
            print(f"{name} [{', '.join(types)}]" if args.show_types else name)
    return 0


def _resolve_type(node, topic, given):
    if given:
        return msg_yaml.message_class(given)
    type_name = graph.wait_for_topic_type(node, topic, timeout=1.0)
    if type_name is None:
        print(f'WARNING: topic [{topic}] does not appear to be published yet', file=sys.stderr)
        type_name = graph.wait_for_topic_type(node, topic, timeout=None)
    return msg_yaml.message_class(type_name)


def _select_field(msg, field):
    value = msg
    for part in field.split('.'):
        if not msg_yaml.is_message(value) or part not in value.get_fields_and_field_types():
            raise ValueError(f"invalid field '{field}' for {type(msg).__name__}")
        value = getattr(value, part)
    return value


def _echo(args) -> int:
    import rclpy
    with graph.cli_node() as node:
        cls = _resolve_type(node, args.topic_name, args.message_type)
        if args.field:
            _select_field(cls(), args.field)          # fail early on a bad field
        truncate = None if args.full_length else args.truncate_length
        done = []

        def on_message(msg):
            value = _select_field(msg, args.field) if args.field else msg
            if msg_yaml.is_message(value) or isinstance(value, (list, tuple)) or hasattr(value, 'tolist'):
                text = msg_yaml.to_yaml(value, truncate)
            else:
                text = f'{msg_yaml.to_plain(value, truncate)}\n'
            sys.stdout.write(text + '---\n')
            sys.stdout.flush()
            done.append(True)

        qos = graph.apply_qos_arguments(graph.subscriber_qos(node, args.topic_name), args)
        node.create_subscription(cls, args.topic_name, on_message, qos)
        while rclpy.ok() and not (args.once and done):
            rclpy.spin_once(node, timeout_sec=0.1)
    return 0


def _pub(args) -> int:
    import rclpy
    from rclpy.duration import Duration
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    if args.rate <= 0:
        raise ValueError('rate must be greater than zero')
    cls = msg_yaml.message_class(args.message_type)
    try:
        values = yaml.safe_load(args.values)
    except yaml.YAMLError as error:
        raise ValueError(f'the passed value needs to be a dictionary in YAML format: {error}') from None
    with graph.cli_node() as node:
        msg = msg_yaml.set_fields(cls(), values, clock=node.get_clock)
        qos = graph.apply_qos_arguments(QoSProfile(depth=10), args)
        publisher = node.create_publisher(cls, args.topic_name, qos)
        times = 1 if args.once else args.times
        wait = args.wait_matching_subscriptions
        wait = (1 if times else 0) if wait is None else wait
        if wait:
            print(f'Waiting for at least {wait} matching subscription(s)...')
            while publisher.get_subscription_count() < wait:
                graph.spin_for(node, 0.1)
        print('publisher: beginning loop')
        count = 0
        period = 1.0 / args.rate
        while rclpy.ok():
            count += 1
            if values and 'header' in values and values['header'] == 'auto':
                msg.header.stamp = node.get_clock().now().to_msg()
            print(f'publishing #{count}: {msg!r}\n')
            sys.stdout.flush()
            publisher.publish(msg)
            if times and count >= times:
                break
            graph.spin_for(node, period)
        if qos.reliability == ReliabilityPolicy.RELIABLE:
            # A reader that the writer matched may not have matched the writer yet (discovery is
            # not symmetric): stay until every reader acknowledged, or it would miss the message.
            publisher.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT))
        graph.spin_for(node, args.keep_alive)
    return 0


def _info(args) -> int:
    with graph.cli_node() as node:
        found = graph.wait_for_topic_type(node, args.topic_name, timeout=args.spin_time)
        graph.spin_for(node, 0.5)                 # let the other endpoints of the topic show up
        types = graph.topic_types(node).get(args.topic_name)
        if found is None or not types:
            print(f"Unknown topic '{args.topic_name}'", file=sys.stderr)
            return 1
        print(f"Type: {', '.join(types)}")
        print(f'Publisher count: {node.count_publishers(args.topic_name)}')
        print(f'Subscription count: {node.count_subscribers(args.topic_name)}')
    return 0


def _hz(args) -> int:
    import rclpy
    with graph.cli_node() as node:
        cls = _resolve_type(node, args.topic_name, None)
        stamps = []
        node.create_subscription(cls, args.topic_name, lambda _m: stamps.append(time.monotonic()),
                                 graph.subscriber_qos(node, args.topic_name))
        last_print = time.monotonic()
        while rclpy.ok():
            rclpy.spin_once(node, timeout_sec=0.05)
            del stamps[:-args.window - 1]
            if time.monotonic() - last_print >= 1.0:
                last_print = time.monotonic()
                if len(stamps) < 2:
                    continue
                gaps = [b - a for a, b in zip(stamps, stamps[1:])]
                mean = sum(gaps) / len(gaps)
                std = math.sqrt(sum((g - mean) ** 2 for g in gaps) / len(gaps))
                print(f'average rate: {1.0 / mean:.3f}\n\tmin: {min(gaps):.3f}s max: {max(gaps):.3f}s '
                      f'std dev: {std:.5f}s window: {len(gaps) + 1}')
                sys.stdout.flush()
    return 0
