"""Bring the whole node graph up at once (the project has no `launch`): sim, perception, ppe, planner.

    ros2 run push_planner bringup                       # simulator on a novel object + the rest
    ros2 run push_planner bringup --no-sim              # a real robot driver provides the topics
    ros2 run push_planner bringup --sim-args mode:=fast object:=arrow
    ros2 run push_planner bringup --record bags/run1   # and a recorder (ros2 run push_planner record)

Each node is its own process; Ctrl-C stops them all, and if one exits the others are stopped and
its exit code is returned. Each runs through `stop_with_parent`, so it also stops (SIGINT) when
bringup itself is killed.
"""
import argparse
import os
import signal
import subprocess
import sys
import time

from push_perception.cli import parse_strict
from push_planner.nodes.stop_with_parent import guarded

NODES = [('push_sim', 'sim'), ('push_perception', 'perception'), ('push_planner', 'ppe'),
         ('push_planner', 'planner')]


def executable(package: str, name: str) -> str:
    from ament_index_python.packages import get_package_prefix
    path = os.path.join(get_package_prefix(package), 'lib', package, name)
    if not os.access(path, os.X_OK):
        raise FileNotFoundError(f"no executable '{name}' in package '{package}' ({path})")
    return path


def ros_args(assignments: list[str]) -> list[str]:
    """['a:=1', 'b:=x'] -> ['--ros-args', '-p', 'a:=1', '-p', 'b:=x'] (empty for none)."""
    out = []
    for item in assignments:
        if ':=' not in item:
            raise ValueError(f"parameter '{item}' must look like name:=value")
        out += ['-p', item]
    return ['--ros-args', *out] if out else []


def commands(args) -> list[list[str]]:
    extra = {'sim': args.sim_args, 'perception': args.perception_args, 'ppe': args.ppe_args,
             'planner': args.planner_args}
    cmds = [[executable(pkg, name), *ros_args(extra[name])] for pkg, name in NODES
            if not (args.no_sim and name == 'sim')]
    if args.record:                     # first, so that it sees the nodes' first messages
        cmds.insert(0, [executable('push_planner', 'record'), '-o', args.record])
    return cmds


def stop_all(procs: list[subprocess.Popen], grace: float = 0.0, timeout: float = 10.0) -> None:
    """SIGINT every node still running after `grace` s (a terminal's Ctrl-C reached them already), then kill."""
    deadline = time.monotonic() + grace
    while grace and time.monotonic() < deadline and any(p.poll() is None for p in procs):
        time.sleep(0.05)
    for proc in procs:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
    deadline = time.monotonic() + timeout
    for proc in procs:
        try:
            proc.wait(timeout=max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def stop_group(proc: subprocess.Popen, timeout: float) -> None:
    """SIGINT the process group, then SIGKILL it if it is still running after timeout s."""
    if proc.poll() is not None:
        return
    for sig in (signal.SIGINT, signal.SIGKILL):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            return
        try:
            proc.wait(timeout)
            return
        except subprocess.TimeoutExpired:
            continue


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--no-sim', action='store_true', help='leave the simulator out (real driver)')
    for name in ('sim', 'perception', 'ppe', 'planner'):
        parser.add_argument(f'--{name}-args', nargs='*', default=[], metavar='NAME:=VALUE',
                            help=f'parameters of the {name} node')
    parser.add_argument('--record', metavar='DIR', default=None,
                        help='also record every topic into the new bag directory DIR')
    args = parse_strict(parser, argv)
    try:
        cmds = commands(args)
    except (FileNotFoundError, ValueError) as error:
        print(f'bringup: {error}', file=sys.stderr)
        return 1
    procs = [subprocess.Popen(guarded(cmd)) for cmd in cmds]     # each stops when bringup dies
    print(f'bringup: started {", ".join(os.path.basename(c[0]) for c in cmds)} '
          f'(pids {", ".join(str(p.pid) for p in procs)}); Ctrl-C stops them', flush=True)
    code, grace = 0, 0.0
    try:
        while all(p.poll() is None for p in procs):
            time.sleep(0.2)
        ended = next(i for i, p in enumerate(procs) if p.poll() is not None)
        code = procs[ended].returncode
        print(f'bringup: {os.path.basename(cmds[ended][0])} exited with {code}; stopping the others',
              file=sys.stderr)
    except KeyboardInterrupt:
        grace = 3.0
    finally:
        stop_all(procs, grace)
    return code


if __name__ == '__main__':
    sys.exit(main())
