"""An rclpy ActionClient whose futures always complete when used from several threads.

rclpy's ActionClient (Jazzy 7.1) sends a request and only then records the future waiting for
its answer; an executor thread that takes the answer in between finds no future, logs "Ignoring
unexpected goal response" and drops it, and the caller waits forever (ros2/rclpy#1123). push_ur
sends from its worker thread while a MultiThreadedExecutor spins, which hits that race now and
then (a push lost to "controller did not answer the goal request"). Here sending and recording
happen under one lock that taking the answers waits for.
"""
import threading

from rclpy.action import ActionClient


class LockedActionClient(ActionClient):
    """ActionClient with its requests and the taking of their answers serialised."""

    def __init__(self, *args, **kwargs):
        self._request_lock = threading.RLock()
        super().__init__(*args, **kwargs)

    def send_goal_async(self, *args, **kwargs):
        with self._request_lock:
            return super().send_goal_async(*args, **kwargs)

    def _cancel_goal_async(self, *args, **kwargs):
        with self._request_lock:
            return super()._cancel_goal_async(*args, **kwargs)

    def _get_result_async(self, *args, **kwargs):
        with self._request_lock:
            return super()._get_result_async(*args, **kwargs)

    def take_data(self):
        with self._request_lock:
            return super().take_data()
