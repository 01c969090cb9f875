"""The end of every node's main(): spin until Ctrl-C or an external shutdown, then clean up."""
import signal
import threading

import rclpy
from rclpy.executors import ExternalShutdownException


def spin_until_shutdown(node, executor=None) -> None:
    """Spins `node` (on `executor` if given), then destroys it and shuts rclpy down."""
    try:
        if executor is None:
            rclpy.spin(node)
        else:
            executor.add_node(node)
            executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def stop_on_signals() -> threading.Event:
    """An event the first SIGINT or SIGTERM sets; every later one is ignored. For a process that
    must finish writing a file: `ros2 run` forwards the Ctrl-C its process group already got, and
    a second signal while the file closes must not cut it short. (rclpy.init with
    SignalHandlerOptions.NO leaves these handlers alone.)"""
    stop = threading.Event()

    def on_signal(_signum, _frame):
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, signal.SIG_IGN)
        stop.set()

    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, on_signal)
    return stop


def spin_until_stopped(node, stop: threading.Event) -> None:
    """Spins `node` until `stop` is set or rclpy shuts down (the caller cleans up)."""
    try:
        while not stop.is_set() and rclpy.ok():
            rclpy.spin_once(node, timeout_sec=0.1)
    except ExternalShutdownException:
        pass
