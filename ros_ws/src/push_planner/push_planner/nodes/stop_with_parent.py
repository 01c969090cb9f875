"""Nodes that stop with their launcher: `python -m push_planner.nodes.stop_with_parent PID CMD...`.

The launchers (bringup, the node-graph evaluator, the demo and the soak) stop their nodes in order
on Ctrl-C. A launcher killed by SIGTERM or SIGKILL cannot, and its nodes would run on: a later
graph on the same ROS domain would then mix its pushes and statuses with theirs. `guarded(cmd)`
runs cmd through this module, which asks Linux for SIGINT (each node's clean shutdown) when the
process that started it dies (prctl PR_SET_PDEATHSIG, kept across the exec of cmd) and then
becomes cmd. PID is the launcher's, to catch one that died before the request. The signal follows
the launcher's thread that started the child, so a launcher starts its nodes from a thread that
outlives them (its main thread). Elsewhere than on Linux cmd runs unguarded.
"""
from __future__ import annotations

import ctypes
import os
import signal
import sys

PR_SET_PDEATHSIG = 1


def guarded(cmd: list[str]) -> list[str]:
    """cmd, run so that it gets SIGINT when this process dies."""
    return [sys.executable, '-m', 'push_planner.nodes.stop_with_parent', str(os.getpid()), *cmd]


def main(argv=None) -> int | None:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) < 2 or not argv[0].isdigit():
        print('usage: python -m push_planner.nodes.stop_with_parent PID CMD...', file=sys.stderr)
        return 2
    parent, cmd = int(argv[0]), argv[1:]
    if sys.platform.startswith('linux'):
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGINT), 0, 0, 0) != 0:
            raise OSError(ctypes.get_errno(), 'prctl(PR_SET_PDEATHSIG) failed')
    if os.getppid() != parent:
        print(f'stop_with_parent: launcher {parent} is gone; not starting {cmd[0]}', file=sys.stderr)
        return 1
    os.execvp(cmd[0], cmd)           # becomes cmd (or raises)


if __name__ == '__main__':
    sys.exit(main())
