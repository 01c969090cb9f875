"""PushCommand ids that stay unique across processes: a random 64-bit base per sender plus a counter.

Two senders (two planner runs, the planner and a test) draw independent bases, so a result left
over from one is never taken for a command of the other (two senders collide only if they draw
the same base: odds 2**-31 per pair). Bases are multiples of 2**32 at or above 2**32, so ids never
match small hand-typed ones (`ros2 topic pub ... {id: 1}`).
"""
import secrets

COUNTER_BITS = 32


class CommandIds:
    """Hands out the ids of one sender: base + 1, base + 2, ... (below 2**64 for 2**32 ids)."""

    def __init__(self, base: int | None = None):
        if base is None:
            base = (secrets.randbits(63 - COUNTER_BITS) + 1) << COUNTER_BITS
        self.base = int(base)
        self._count = 0

    def next(self) -> int:
        self._count += 1
        return self.base + self._count

    def issued(self, command_id: int) -> bool:
        """Whether `command_id` is one this sender handed out."""
        return self.base < int(command_id) <= self.base + self._count
