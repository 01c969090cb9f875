"""Bring the whole node graph up at once (the project has no `launch`): sim, perception, ppe, planner.

    ros2 run push_planner bringup                       # simulator on a novel object + the rest
    ros2 run push_planner bringup --no-sim              # a real robot driver provides the topics
    ros2 run push_planner bringup --sim-args mode:=fast object:=arrow
    ros2 run push_planner bringup --record bags/run1   # and a recorder (ros2 run push_planner record)
    ros2 run push_planner bringup --view                # and the live view for Foxglove (docs/VIEW.md)
    ros2 run push_planner bringup --robot ur            # push_ur drives the sim playing ur_robot_driver
    ros2 run push_planner bringup --robot ur --no-sim --ur-args ur_type:=ur10e   # a real UR arm
    ros2 run push_planner bringup --robot ur --camera rgbd      # and the sim as an RGB-D camera
    ros2 run push_planner bringup --robot ur --camera rgbd --no-sim --calibration table.yaml

`--robot ur` starts push_ur's driver, which turns /push/command into FollowJointTrajectory goals
(docs/REAL_ROBOT.md); with the sim, the sim serves ur_robot_driver's interfaces (interface:=ur).
`--camera rgbd` starts rgbd_mask, which makes /push/mask from a RealSense's colour and depth; it
needs a calibration (`ros2 run push_perception calibrate`): with the sim and no --calibration,
bringup calibrates from the sim's board first, then hides the board.

Each node is its own process; Ctrl-C stops them all, and if one exits the others are stopped and
its exit code is returned. Each runs through `stop_with_parent`, so it also stops (SIGINT) when
bringup itself is killed.
"""
import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time

from push_perception.cli import parse_strict
from push_planner.nodes.stop_with_parent import guarded

SIM, DRIVER, RGBD = ('push_sim', 'sim'), ('push_ur', 'driver'), ('push_perception', 'rgbd_mask')
GRAPH = [('push_perception', 'perception'), ('push_planner', 'ppe'), ('push_planner', 'planner')]
CALIBRATION_TIMEOUT = 60.0     # s for the sim's first images and the board's detection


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


def nodes(args, calibration: str | None) -> list[tuple[tuple[str, str], list[str]]]:
    """((package, executable), parameters) of each node, in start order. The hardware modes'
    parameters come first, so that a user's own (--sim-args, ...) override them."""
    ur, rgbd = args.robot == 'ur', args.camera == 'rgbd'
    out = []
    if not args.no_sim:
        hardware = (['interface:=ur', 'mode:=arm'] if ur else []) + (['camera:=rgbd'] if rgbd else [])
        out.append((SIM, hardware + args.sim_args))
    if ur:
        driver = ([] if args.no_sim else ['reset_service:=/sim/reset'])
        driver += [f'calibration:={args.calibration}'] if args.calibration else []   # its robot_base
        out.append((DRIVER, driver + args.ur_args))
    if rgbd:
        sim_frames = [] if args.no_sim else ['reliable_input:=true']   # the sim publishes reliably
        out.append((RGBD, [f'calibration:={calibration}'] + sim_frames + args.rgbd_args))
    extra = {'perception': args.perception_args, 'ppe': args.ppe_args, 'planner': args.planner_args}
    out += [((pkg, name), extra[name]) for pkg, name in GRAPH]
    return out


def commands(args, calibration: str | None = None) -> list[list[str]]:
    """The command line of every process bringup starts (the recorder first, so that it sees the
    nodes' first messages)."""
    cmds = [[executable(*node), *ros_args(params)] for node, params in nodes(args, calibration)]
    if args.record:
        cmds.insert(0, [executable('push_planner', 'record'), '-o', args.record])
    if args.view or args.view_save:
        save = ['--save', args.view_save] if args.view_save else []
        cmds.insert(0, [executable('push_planner', 'view'), *save])
    return cmds


def check_args(args) -> str:
    """Why these options cannot run together ('' if they can)."""
    if args.camera == 'rgbd' and args.robot != 'ur':
        return '--camera rgbd needs --robot ur (the sim plays the camera only with the UR arm)'
    if args.camera == 'rgbd' and args.no_sim and not args.calibration:
        return ('--camera rgbd --no-sim needs --calibration FILE '
                '(ros2 run push_perception calibrate --out FILE)')
    if args.calibration and not os.path.isfile(args.calibration):
        return f'no calibration file {args.calibration}'
    return ''


def calibrate_on_sim(sim: subprocess.Popen, out: str) -> int:
    """Calibrate from the sim's board (the sim is already starting), then hide the board for
    pushing (/sim/board). The exit code of the calibration, or 1 if the board stays shown."""
    code = subprocess.call(guarded([executable('push_perception', 'calibrate'), '--out', out,
                                    '--timeout', str(CALIBRATION_TIMEOUT), '--reliable']))
    if code != 0 or sim.poll() is not None:
        return code or 1
    import rclpy
    from std_srvs.srv import SetBool
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node('bringup_board', context=context)
        client = node.create_client(SetBool, '/sim/board')
        if not client.wait_for_service(timeout_sec=10.0):
            print('bringup: /sim/board did not come up', file=sys.stderr)
            return 1
        future = client.call_async(SetBool.Request(data=False))
        executor = rclpy.executors.SingleThreadedExecutor(context=context)
        executor.add_node(node)
        executor.spin_until_future_complete(future, timeout_sec=10.0)
        ok = future.done() and future.result().success
        return 0 if ok else 1
    finally:
        context.try_shutdown()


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


def build_parser() -> argparse.ArgumentParser:
    """bringup's options."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--no-sim', action='store_true', help='leave the simulator out (real driver)')
    parser.add_argument('--robot', choices=('sim', 'ur'), default='sim',
                        help="sim: the simulator executes /push/command itself; ur: push_ur's driver "
                             'executes them through ur_robot_driver (or the sim playing it)')
    parser.add_argument('--camera', choices=('mask', 'rgbd'), default='mask',
                        help='mask: the driver publishes /push/mask; rgbd: rgbd_mask makes it from a '
                             "RealSense's colour and depth (or the sim playing it)")
    parser.add_argument('--calibration', metavar='FILE', default=None,
                        help='the camera calibration (calibrate --out FILE) for --camera rgbd; with '
                             'the sim and none given, bringup calibrates first')
    for name in ('sim', 'ur', 'rgbd', 'perception', 'ppe', 'planner'):
        parser.add_argument(f'--{name}-args', nargs='*', default=[], metavar='NAME:=VALUE',
                            help=f'parameters of the {name} node')
    parser.add_argument('--record', metavar='DIR', default=None,
                        help='also record every topic into the new bag directory DIR')
    parser.add_argument('--view', action='store_true',
                        help='also start the live view (ros2 run push_planner view, ws://127.0.0.1:8765)')
    parser.add_argument('--view-save', metavar='FILE', default=None,
                        help='start the view and save what it shows to the MCAP file FILE')
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parse_strict(parser, argv)
    problem = check_args(args)
    try:
        cmds = commands(args, args.calibration)
    except (FileNotFoundError, ValueError) as error:
        problem = problem or str(error)
    if problem:
        print(f'bringup: {problem}', file=sys.stderr)
        return 1
    # The terminal's Ctrl-C reaches bringup twice (from the terminal and forwarded by `ros2 run`)
    # and every node once: the first one ends the wait below, the rest are ignored. The handler
    # takes no lock (a threading.Event's set() does, and the second signal, landing while the
    # first handler held it, deadlocked bringup): it appends to a list.
    interrupted: list[bool] = []
    signal.signal(signal.SIGINT, lambda *_: interrupted.append(True))
    procs, started, code = [], [], 0
    try:
        with tempfile.TemporaryDirectory(prefix='bringup_') as tmp:
            if args.camera == 'rgbd' and not args.calibration and not args.no_sim:
                calibration = os.path.join(tmp, 'calibration.yaml')
                cmds = commands(args, calibration)
                sim = next(c for c in cmds if os.path.basename(c[0]) == 'sim')
                cmds.remove(sim)
                procs.append(subprocess.Popen(guarded(sim)))
                started.append(sim)
                if calibrate_on_sim(procs[0], calibration) != 0 or interrupted:
                    print('bringup: calibration on the sim failed or was interrupted; stopping',
                          file=sys.stderr)
                    return 1
            procs += [subprocess.Popen(guarded(cmd)) for cmd in cmds]   # each stops when bringup dies
            names = [os.path.basename(c[0]) for c in started + cmds]
            print(f'bringup: started {", ".join(names)} (pids {", ".join(str(p.pid) for p in procs)}); '
                  'Ctrl-C stops them', flush=True)
            while not interrupted and all(p.poll() is None for p in procs):
                time.sleep(0.2)
            if not interrupted:
                ended = next(i for i, p in enumerate(procs) if p.poll() is not None)
                code = procs[ended].returncode
                print(f'bringup: {names[ended]} exited with {code}; stopping the others',
                      file=sys.stderr)
    finally:
        stop_all(procs, 3.0 if interrupted else 0.0)
    return code


if __name__ == '__main__':
    sys.exit(main())
