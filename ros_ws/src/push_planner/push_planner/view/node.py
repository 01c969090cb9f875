"""`ros2 run push_planner view`: the running graph, live, in the Foxglove app (docs/VIEW.md).

    ros2 run push_planner view                      # a Foxglove WebSocket server on ws://127.0.0.1:8765
    ros2 run push_planner view --save out/view.mcap # and everything it shows into an MCAP file
    ros2 run push_planner view bags/run1            # a recorded bag (record, bringup --record), paced
    ros2 run push_planner view bags/run1 --save out/run1_view.mcap --no-server   # converted, then exit

It subscribes the graph's topics (push_planner.view.model.TOPICS) with depth 1: the camera-like
and per-decision streams best effort (SENSOR_DATA), the latched state transient local. Callbacks
only hand the newest message to a worker thread (latest wins: a slow view drops frames, the graph
never waits for it), which turns it into Foxglove scene entities, images, transforms, JSON series
and log lines. With the simulator running it also asks /sim/ground_truth for the true PCOM of each
estimate (the PCOM error series); without it, nothing is missing but that. Ctrl-C closes the file.
"""
from __future__ import annotations

import argparse
import sys
import threading
import time

from push_perception.cli import parse_strict
from push_perception.ros_io import stamp_ns
from push_perception.spin import spin_until_stopped, stop_on_signals
from push_planner.view import model
from push_planner.view.mailbox import Mailbox
from push_planner.view.model import ViewModel
from push_planner.view.sink import ViewSink

REFRESH_PERIOD = 2.0      # s between repeats of the current scene for late WebSocket clients
TICK_PERIOD = 1.0         # s between checks for topics that stopped
BATCH_PERIOD = 0.05       # s at least between two drains of the mailbox: at most 20 frames/s a topic


def make_node(mailbox: Mailbox, truth: bool):
    """The ROS node: one depth-1 subscription per topic of model.TOPICS, feeding `mailbox`."""
    from rclpy.node import Node
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    from push_perception.qos import SENSOR_DATA
    from push_planner.recording.msgdefs import message_class

    stream = QoSProfile(depth=1, history=SENSOR_DATA.history, reliability=SENSOR_DATA.reliability,
                        durability=SENSOR_DATA.durability)
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)

    class ViewNode(Node):
        def __init__(self):
            super().__init__('push_view')
            for topic, (type_name, kind) in model.TOPICS.items():
                self.create_subscription(message_class(type_name), topic, self._handler(topic),
                                         stream if kind == 'stream' else latched)
            self._truth = None
            if truth:
                from push_msgs.srv import GetGroundTruth
                self._truth = self.create_client(GetGroundTruth, model.TRUTH)

        def _handler(self, topic: str):
            clock, heard = self.get_clock(), []

            def on_message(msg):
                if not heard:           # what the view hears, once per topic (which nodes reach it)
                    heard.append(True)
                    self.get_logger().info(f'view: hearing {topic}')
                mailbox.put(topic, (msg, clock.now().nanoseconds))
            return on_message

        def ask_truth(self, pcom_msg) -> None:
            """The sim's true PCOM when it rendered the frame this estimate came from (only where
            the sim runs), into the mailbox as model.TRUTH."""
            if self._truth is None or not self._truth.service_is_ready():
                return
            from push_msgs.srv import GetGroundTruth
            stamp = pcom_msg.header.stamp
            future = self._truth.call_async(GetGroundTruth.Request(mask_stamp=stamp))
            clock = self.get_clock()
            future.add_done_callback(lambda f: f.result() is not None and mailbox.put(
                model.TRUTH, ((stamp_ns(stamp), f.result()), clock.now().nanoseconds)))

    return ViewNode()


class Worker(threading.Thread):
    """Drains the mailbox into the model and the sink until `stop` is set."""

    def __init__(self, mailbox: Mailbox, view: ViewModel, sink: ViewSink, node, stop: threading.Event):
        super().__init__(daemon=True)
        self.mailbox, self.view, self.sink, self.node, self.stop = mailbox, view, sink, node, stop

    def run(self) -> None:
        next_tick = next_refresh = time.monotonic()
        while not self.stop.wait(BATCH_PERIOD):
            self._drain(0.2)
            now = time.monotonic()
            if now >= next_tick:
                records = self.view.tick(now, time.time_ns())
                self.sink.write(records)
                warn_in_log(self.node.get_logger(), records)
                next_tick = now + TICK_PERIOD
            if now >= next_refresh:
                self.sink.refresh(self.view.snapshot(time.time_ns()))
                next_refresh = now + REFRESH_PERIOD
        self._drain(0.0)                 # what came before the stop still reaches the file

    def _drain(self, timeout: float) -> None:
        for topic, (msg, t_ns) in self.mailbox.take(timeout):
            records = self.view.on(topic, msg, t_ns, now_s=time.monotonic())
            self.sink.write(records)
            warn_in_log(self.node.get_logger(), records)
            if topic == '/push/pcom':
                self.node.ask_truth(msg)


def warn_in_log(logger, records) -> None:
    for r in records:
        if r.channel == model.LOG:
            logger.warning(r.text)




def replay(bag, view: ViewModel, sink: ViewSink, stop: threading.Event, rate: float | None) -> int:
    """A recorded bag through the model into the sink, at `rate` times its pace (None: at once);
    the number of messages shown."""
    from rclpy.serialization import deserialize_message

    from push_planner.recording.bag import read_messages
    from push_planner.recording.msgdefs import message_class
    classes, shown, first, wall0 = {}, 0, None, time.monotonic()
    for m in read_messages(bag, topics=list(model.TOPICS)):
        if stop.is_set():
            break
        first = m.log_time_ns if first is None else first
        if rate:
            delay = wall0 + (m.log_time_ns - first) / 1e9 / rate - time.monotonic()
            if delay > 0 and stop.wait(delay):
                break
        try:
            msg = deserialize_message(m.data, classes.setdefault(m.type, message_class(m.type)))
        except Exception as error:        # noqa: BLE001 - a broken record is reported, not fatal
            sink.write(view.warn(m.topic, f'{m.topic}: cannot decode {m.type}: {error}', m.log_time_ns))
            continue
        sink.write(view.on(m.topic, msg, m.log_time_ns))
        shown += 1
    return shown


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='view', description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('bag', nargs='?', default=None, help='a recorded bag (directory or .mcap) to show')
    p.add_argument('--save', metavar='FILE', default=None, help='also write what it shows to this MCAP file')
    p.add_argument('--overwrite', action='store_true', help='replace an existing --save file')
    p.add_argument('--port', type=int, default=8765, help='WebSocket port (0: any free one)')
    p.add_argument('--host', default='127.0.0.1', help='address to serve on (0.0.0.0: every interface)')
    p.add_argument('--no-server', action='store_true', help='no WebSocket server (with --save)')
    p.add_argument('--rate', type=float, default=1.0, help="a bag's playback speed (with the server)")
    p.add_argument('--no-truth', action='store_true', help='never ask /sim/ground_truth')
    return p


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parse_strict(build_parser(), argv)
    if args.no_server and not args.save:
        print('view: --no-server needs --save FILE (else it shows nothing)', file=sys.stderr)
        return 2
    stop = stop_on_signals()                        # the first one stops; the file still closes
    try:
        sink = ViewSink(None if args.no_server else args.port, args.host, args.save, args.overwrite)
    except Exception as error:                      # noqa: BLE001 - port taken, file exists, ...
        print(f'view: {error}', file=sys.stderr)
        return 1
    if sink.port is not None:
        print(f'view: Foxglove WebSocket server on ws://{args.host}:{sink.port} '
              '(Foxglove app: Open connection, Foxglove WebSocket)', flush=True)
    view = ViewModel()
    try:
        if args.bag:
            shown = replay(args.bag, view, sink, stop, None if args.no_server else args.rate)
            print(f'view: showed {shown} messages of {args.bag}', flush=True)
            while sink.port is not None and not stop.wait(REFRESH_PERIOD):
                sink.refresh(view.snapshot(time.time_ns()))
        else:
            run_live(args, view, sink, stop)
    finally:
        sink.close()
        if args.save:
            print(f'view: wrote {args.save} ({sink.written} messages, {view.warnings} warnings)', flush=True)
    return 0


def run_live(args, view: ViewModel, sink: ViewSink, stop: threading.Event) -> None:
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    rclpy.init(args=['view', *sys.argv[1:]], signal_handler_options=SignalHandlerOptions.NO)
    mailbox = Mailbox()
    node = make_node(mailbox, truth=not args.no_truth)
    worker = Worker(mailbox, view, sink, node, stop)
    worker.start()
    try:
        spin_until_stopped(node, stop)
    finally:
        stop.set()
        worker.join(5.0)
        dropped = sum(mailbox.dropped.values())
        node.get_logger().info(f'view: stopped; {dropped} frames dropped (latest wins)')
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
