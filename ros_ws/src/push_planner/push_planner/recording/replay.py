"""`ros2 run push_planner replay BAG`: republish a recording, paced by its receive times.

    ros2 run push_planner replay bags/episode                     # as recorded
    ros2 run push_planner replay bags/episode --rate 4            # four times faster
    ros2 run push_planner replay bags/episode --topics /push/mask /push/camera_info /push/camera_pose
    ros2 run push_planner replay bags/episode --delay 2           # 2 s more before the first message

Each message goes out as it was recorded (serialized bytes, so its header stamp is the recorded
one), on a publisher with the QoS the recorded publishers offered, after waiting `--wait` s for
subscribers and then `--delay` s (as rosbag2's `play --delay`: a subscriber this process sees may
not see this process yet, and drops what comes before it does). Run perception, the PPE or the
planner against it to replay an episode offline.
"""
from __future__ import annotations

import argparse
import sys
import time

import rclpy
import yaml
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from push_perception.cli import parse_strict
from push_planner.recording.bag import bag_topics, read_messages
from push_planner.recording.msgdefs import message_class


def publisher_qos(offered_yaml: str) -> QoSProfile:
    """Reliable / latched as the recorded publishers were (rosbag2's offered_qos_profiles text)."""
    offered = yaml.safe_load(offered_yaml or '[]') or []
    reliable = all(q.get('reliability') == int(ReliabilityPolicy.RELIABLE) for q in offered)
    latched = bool(offered) and all(q.get('durability') == int(DurabilityPolicy.TRANSIENT_LOCAL)
                                    for q in offered)
    return QoSProfile(depth=1 if latched else 100,
                      reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def schedule(log_times_ns: list[int], rate: float) -> list[float]:
    """Seconds after the start at which each message is sent (the first at 0)."""
    if rate <= 0:
        raise ValueError(f'rate must be positive, got {rate}')
    if not log_times_ns:
        return []
    t0 = log_times_ns[0]
    return [(t - t0) / 1e9 / rate for t in log_times_ns]


def replay(node, bag, rate: float = 1.0, topics=None, wait: float = 1.0, delay: float = 0.0) -> dict[str, int]:
    """Publishes the bag's messages (or those of `topics`) in time, `delay` s after every topic has
    a subscriber (or `wait` s passed); returns the counts sent."""
    publishers = {}
    for t in bag_topics(bag):
        if topics is not None and t.name not in topics:
            continue
        try:
            publishers[t.name] = node.create_publisher(message_class(t.type), t.name,
                                                       publisher_qos(t.qos))
        except (ImportError, AttributeError, ValueError) as error:
            print(f'replay: {t.name} left out: no message type {t.type} here ({error})',
                  file=sys.stderr)
    deadline = time.monotonic() + wait
    while time.monotonic() < deadline and any(p.get_subscription_count() == 0
                                              for p in publishers.values()):
        time.sleep(0.05)
    time.sleep(delay)
    messages = list(read_messages(bag, topics=list(publishers)))
    sent = dict.fromkeys(publishers, 0)
    start = time.monotonic()
    for offset, msg in zip(schedule([m.log_time_ns for m in messages], rate), messages):
        delay = start + offset - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        publishers[msg.topic].publish(msg.data)
        sent[msg.topic] += 1
    return sent


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog='replay', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('bag', help='bag directory (or its .mcap file)')
    parser.add_argument('--rate', type=float, default=1.0, help='speed factor (default 1)')
    parser.add_argument('--topics', nargs='+', default=None, help='only these topics')
    parser.add_argument('--wait', type=float, default=2.0,
                        help='seconds to wait for subscribers before the first message')
    parser.add_argument('--delay', type=float, default=0.0,
                        help='seconds more before the first message, once the subscribers are there')
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parse_strict(parser, argv)
    if args.rate <= 0:
        parser.error('--rate must be positive')
    if not args.delay >= 0:
        parser.error('--delay must not be negative')
    rclpy.init(args=['replay', *argv])
    node = rclpy.create_node('replay')
    try:
        sent = replay(node, args.bag, args.rate, args.topics, args.wait, args.delay)
        time.sleep(0.5)                  # reliable writers deliver before the process ends
        print('replay: sent ' + (', '.join(f'{t} {n}' for t, n in sorted(sent.items()))
                                 or 'nothing'), flush=True)
    except (FileNotFoundError, ValueError) as error:
        print(f'replay: {error}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
