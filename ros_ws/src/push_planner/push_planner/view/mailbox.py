"""Latest-wins hand-over from the subscription callbacks to the view's worker thread.

A callback only stores its message (one slot per topic, a newer one replaces an older one not yet
taken): the graph's executor never waits for the view's conversions, and a slow view drops frames
instead of queueing them."""
from __future__ import annotations

import threading
from collections import Counter


class Mailbox:
    def __init__(self):
        self._slots: dict[str, tuple] = {}
        self._cond = threading.Condition()
        self.dropped: Counter = Counter()

    def put(self, topic: str, item) -> None:
        with self._cond:
            if topic in self._slots:
                self.dropped[topic] += 1
            self._slots[topic] = item
            self._cond.notify()

    def take(self, timeout: float) -> list[tuple[str, object]]:
        """Every waiting (topic, item) in arrival order of their topics, after waiting up to
        `timeout` s for the first; [] if none came."""
        with self._cond:
            if not self._slots:
                self._cond.wait(timeout)
            items, self._slots = list(self._slots.items()), {}
        return items
