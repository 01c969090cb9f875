"""`ros2 action list | info | send_goal [--feedback]`."""
import sys
import threading

import yaml

from ros2_standin import graph, msg_yaml

HELP = 'Various action related sub-commands'
STATUS_NAMES = {1: 'ACCEPTED', 2: 'EXECUTING', 3: 'CANCELING', 4: 'SUCCEEDED', 5: 'CANCELED',
                6: 'ABORTED'}


def add_arguments(parser) -> None:
    verbs = parser.add_subparsers(dest='verb', metavar='Commands', required=True)

    p = verbs.add_parser('list', help='Output a list of action names')
    p.add_argument('-t', '--show-types', action='store_true', help='Additionally show the action type')
    p.add_argument('--spin-time', type=float, default=1.0, help='Seconds to wait for discovery')
    p.set_defaults(main=_list)

    p = verbs.add_parser('info', help='Print information about an action')
    p.add_argument('action_name', help="Name of the ROS action (e.g. '/push/push_to_pose')")
    p.add_argument('-t', '--show-types', action='store_true', help='Additionally show the action type')
    p.add_argument('-c', '--count', action='store_true',
                   help='Only display the number of action clients and action servers')
    p.add_argument('--spin-time', type=float, default=1.0, help='Seconds to wait for discovery')
    p.set_defaults(main=_info)

    p = verbs.add_parser('send_goal', help='Send an action goal')
    p.add_argument('action_name', help="Name of the ROS action (e.g. '/push/push_to_pose')")
    p.add_argument('action_type', help="Type of the ROS action (e.g. 'push_msgs/action/PushToPose')")
    p.add_argument('goal', nargs='?', default='{}', help='Goal request values in YAML format')
    p.add_argument('-f', '--feedback', action='store_true', help='Echo feedback messages for the goal')
    p.set_defaults(main=_send_goal)


def _list(args) -> int:
    from rclpy.action import get_action_names_and_types
    with graph.cli_node() as node:
        graph.spin_for(node, args.spin_time)
        for name, types in sorted(get_action_names_and_types(node)):
            print(f"{name} [{', '.join(types)}]" if args.show_types else name)
    return 0


def _endpoints(node, action_name: str, by_node) -> list[tuple[str, list[str]]]:
    """(node, types) of every node that has `action_name` in `by_node(node, name, namespace)`."""
    found = []
    for full_name in graph.node_names(node, include_hidden=True):
        namespace, _, name = full_name.rpartition('/')
        for action, types in by_node(node, name, namespace or '/'):
            if action == action_name:
                found.append((full_name, types))
    return found


def _info(args) -> int:
    from rclpy.action.graph import (get_action_client_names_and_types_by_node,
                                    get_action_server_names_and_types_by_node)
    with graph.cli_node() as node:
        graph.spin_for(node, args.spin_time)
        clients = _endpoints(node, args.action_name, get_action_client_names_and_types_by_node)
        servers = _endpoints(node, args.action_name, get_action_server_names_and_types_by_node)
    print(f'Action: {args.action_name}')
    for label, endpoints in (('Action clients', clients), ('Action servers', servers)):
        print(f'{label}: {len(endpoints)}')
        if not args.count:
            for name, types in endpoints:
                print(f"    {name} [{', '.join(types)}]" if args.show_types else f'    {name}')
    return 0


def _action_class(type_name: str):
    parts = type_name.strip('/').split('/')
    if len(parts) == 2:
        parts = [parts[0], 'action', parts[1]]
    try:
        cls = msg_yaml.message_class('/'.join(parts))
    except ValueError:
        raise ValueError('The passed action type is invalid') from None
    if not hasattr(cls, 'Goal'):
        raise ValueError('The passed action type is invalid')
    return cls


def _executor(node):
    import rclpy
    executor = rclpy.executors.SingleThreadedExecutor()
    executor.add_node(node)
    return executor


def _spin_until(executor, future, interrupted=None) -> None:
    """Spins until the future is done, rclpy is down or `interrupted` (an Event) is set."""
    import rclpy
    while rclpy.ok() and not future.done() and not (interrupted is not None and interrupted.is_set()):
        executor.spin_once(timeout_sec=0.1)


def _send_goal(args) -> int:
    cls = _action_class(args.action_type)
    try:
        values = yaml.safe_load(args.goal)
    except yaml.YAMLError as error:
        raise ValueError(f'the goal needs to be a dictionary in YAML format: {error}') from None
    interrupted = threading.Event()          # Ctrl-C sets it: nothing is raised inside rclpy
    with graph.cli_node(on_sigint=lambda *_: interrupted.set()) as node:
        executor = _executor(node)
        try:
            return _run_goal(node, cls, values, args, executor, interrupted)
        finally:                    # before rclpy shuts down: an executor collected after it
            executor.shutdown(timeout_sec=0)    # fails on its destroyed guard conditions


def _run_goal(node, cls, values, args, executor, interrupted) -> int:
    """Sends the goal and prints its feedback and result; Ctrl-C before the goal is accepted ends
    the command, after it cancels the goal (a second Ctrl-C ends the wait for the cancel)."""
    from rclpy.action import ActionClient
    goal = msg_yaml.set_fields(cls.Goal(), values, clock=node.get_clock)
    client = ActionClient(node, cls, args.action_name)

    def on_feedback(message):
        print(f'Feedback:\n    {msg_yaml.to_yaml(message.feedback, None)}', flush=True)

    print('Waiting for an action server to become available...', flush=True)
    while not client.wait_for_server(timeout_sec=0.5):
        if interrupted.is_set():
            return 0
    print(f'Sending goal:\n     {msg_yaml.to_yaml(goal, None)}', flush=True)
    sent = client.send_goal_async(goal, on_feedback if args.feedback else None)
    _spin_until(executor, sent, interrupted)
    if not sent.done():
        return 0
    handle = sent.result()
    if not handle.accepted:
        print('Goal was rejected.')
        return 0
    print(f'Goal accepted with ID: {bytes(handle.goal_id.uuid).hex()}\n', flush=True)
    result = handle.get_result_async()
    _spin_until(executor, result, interrupted)
    if not result.done():
        print('Canceling goal...', flush=True)
        cancel = handle.cancel_goal_async()
        interrupted.clear()
        _spin_until(executor, cancel, interrupted)
        if not cancel.done():                   # a second Ctrl-C: stop waiting for the answer
            return 0
        if not cancel.result().goals_canceling:
            print('Failed to cancel goal', file=sys.stderr)
            return 1
        print('Goal canceled.')
        return 0
    print(f'Result:\n    {msg_yaml.to_yaml(result.result().result, None)}')
    print(f'Goal finished with status: {STATUS_NAMES.get(result.result().status, "UNKNOWN")}')
    return 0
