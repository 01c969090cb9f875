"""Which PushCommands a driver refuses before moving anything, and why (no ROS here).

A command is refused when its frame is not `table`, when it carries no stamp, when it was stamped
before the world's last reset (the world it was planned for is gone), when it is stamped in the
future beyond FUTURE_TOLERANCE (a clock is wrong), or when it is older than `max_age` seconds.
Every driver (the sim, push_ur) checks each command twice: on arrival and again just before executing it.
"""
from dataclasses import dataclass

FUTURE_TOLERANCE = 1.0      # s a stamp may lie ahead of the driver's clock (clock skew)


@dataclass(frozen=True)
class Verdict:
    reason: str = ''           # empty: the command may run
    world_reset: bool = False  # the world was reset after the command was stamped


def check_command(frame_id: str, stamp_ns: int, now_ns: int, last_reset_ns: int,
                  max_age: float) -> Verdict:
    """The verdict on a command stamped `stamp_ns` at driver time `now_ns` (max_age 0: no limit)."""
    if frame_id != 'table':
        return Verdict(f"frame '{frame_id}' is not 'table'")
    if stamp_ns <= 0:
        return Verdict(f'unstamped command (header.stamp {stamp_ns} ns)')
    if stamp_ns < last_reset_ns:
        return Verdict(f'stamped {(last_reset_ns - stamp_ns) / 1e9:.3f} s before the last reset '
                       'of the world', world_reset=True)
    ahead = (stamp_ns - now_ns) / 1e9
    if ahead > FUTURE_TOLERANCE:
        return Verdict(f'stamped {ahead:.3f} s in the future (tolerance {FUTURE_TOLERANCE} s)')
    age = (now_ns - stamp_ns) / 1e9
    if max_age > 0 and age > max_age:
        return Verdict(f'stale: stamped {age:.3f} s ago, max_command_age is {max_age} s')
    return Verdict()
