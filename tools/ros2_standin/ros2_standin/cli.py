"""Argument parsing: `ros2 <command> <verb> ...`, each verb a class with add_arguments() and main()."""
import argparse
import sys

from ros2_standin import (verb_action, verb_interface, verb_node, verb_param, verb_pkg, verb_run,
                          verb_service, verb_topic)

COMMANDS = {
    'run': verb_run,
    'topic': verb_topic,
    'interface': verb_interface,
    'node': verb_node,
    'pkg': verb_pkg,
    'param': verb_param,
    'service': verb_service,
    'action': verb_action,
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='ros2', description='ros2 stand-in (the subset of ros2cli this project uses)')
    commands = parser.add_subparsers(dest='command', metavar='Commands')
    for name, module in COMMANDS.items():
        sub = commands.add_parser(name, help=module.HELP)
        module.add_arguments(sub)
    return parser


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ['run']:
        # Everything after PKG EXE belongs to the executable, flags and --ros-args included.
        return verb_run.main_argv(argv[1:])
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    from rclpy.executors import ExternalShutdownException
    try:
        return args.main(args)
    except (KeyboardInterrupt, ExternalShutdownException):     # Ctrl-C, or SIGTERM through rclpy
        return 0
    except (ValueError, LookupError, TimeoutError) as error:
        print(f'ros2 {args.command}: error: {error}', file=sys.stderr)
        return 1
