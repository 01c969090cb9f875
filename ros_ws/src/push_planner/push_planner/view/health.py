"""Which of the view's input topics went quiet, and warnings that do not flood the log."""
from __future__ import annotations


class TopicWatch:
    """A topic that was heard and then stays silent for `stale_after` s is reported once, and
    once more when it comes back (times in s, any monotonic clock)."""

    def __init__(self, stale_after: dict[str, float]):
        self.stale_after = dict(stale_after)
        self._last: dict[str, float] = {}
        self._stale: set[str] = set()

    def heard(self, topic: str, now: float) -> str:
        """Notes a message; the 'resumed' line if the topic had been reported silent, else ''."""
        self._last[topic] = now
        if topic in self._stale:
            self._stale.discard(topic)
            return f'{topic} resumed'
        return ''

    def silent(self, now: float) -> list[str]:
        """A line for each watched topic that went quiet since the last call."""
        out = []
        for topic, limit in self.stale_after.items():
            last = self._last.get(topic)
            if last is not None and topic not in self._stale and now - last > limit:
                self._stale.add(topic)
                out.append(f'{topic} stopped: nothing for {now - last:.1f} s (limit {limit:.0f} s)')
        return out


class Throttle:
    """Lets a warning of one key through at most once per `period` s, counting the ones held back."""

    def __init__(self, period: float = 5.0):
        self.period = period
        self._last: dict[str, float] = {}
        self._held: dict[str, int] = {}

    def __call__(self, key: str, now: float) -> int | None:
        """None to hold the warning back, else how many of its kind were held back before it."""
        last = self._last.get(key)
        if last is not None and now - last < self.period:
            self._held[key] = self._held.get(key, 0) + 1
            return None
        self._last[key] = now
        return self._held.pop(key, 0)
