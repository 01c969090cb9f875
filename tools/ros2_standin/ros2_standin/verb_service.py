"""`ros2 service list | type | call`."""
import time

import yaml

from ros2_standin import graph, msg_yaml

HELP = 'Various service related sub-commands'


def add_arguments(parser) -> None:
    verbs = parser.add_subparsers(dest='verb', metavar='Commands', required=True)

    p = verbs.add_parser('list', help='Output a list of available services')
    p.add_argument('-t', '--show-types', action='store_true', help='Additionally show the service type')
    p.add_argument('--include-hidden-services', action='store_true', help='Consider hidden services as well')
    p.add_argument('--spin-time', type=float, default=1.0, help='Seconds to wait for discovery')
    p.set_defaults(main=_list)

    p = verbs.add_parser('type', help='Output a service type')
    p.add_argument('service_name', help="Name of the ROS service (e.g. '/sim/reset')")
    p.add_argument('--spin-time', type=float, default=3.0, help='Longest wait for discovery')
    p.set_defaults(main=_type)

    p = verbs.add_parser('call', help='Call a service')
    p.add_argument('service_name', help="Name of the ROS service to call (e.g. '/sim/reset')")
    p.add_argument('service_type', help="Type of the ROS service (e.g. 'push_msgs/srv/ResetEpisode')")
    p.add_argument('values', nargs='?', default='{}', help='Values to fill the request with, in YAML')
    p.add_argument('-r', '--rate', metavar='N', type=float, help='Repeat the call at a specific rate in Hz')
    p.set_defaults(main=_call)


def _service_types(node) -> dict[str, list[str]]:
    return dict(node.get_service_names_and_types())


def _list(args) -> int:
    with graph.cli_node() as node:
        graph.spin_for(node, args.spin_time)
        for name, types in sorted(_service_types(node).items()):
            if graph.is_hidden(name) and not args.include_hidden_services:
                continue
            print(f"{name} [{', '.join(types)}]" if args.show_types else name)
    return 0


def _type(args) -> int:
    with graph.cli_node() as node:
        deadline = time.monotonic() + args.spin_time
        while args.service_name not in _service_types(node) and time.monotonic() < deadline:
            graph.spin_for(node, 0.1)
        types = _service_types(node).get(args.service_name)
    if not types:
        raise LookupError('Unknown service name')
    print('\n'.join(types))
    return 0


def service_class(type_name: str):
    """`pkg/srv/Name` or `pkg/Name` -> the generated service class; ValueError if unknown."""
    parts = type_name.strip('/').split('/')
    if len(parts) == 2:
        parts = [parts[0], 'srv', parts[1]]
    try:
        cls = msg_yaml.message_class('/'.join(parts))
    except ValueError:
        raise ValueError('The passed service type is invalid') from None
    if not (hasattr(cls, 'Request') and hasattr(cls, 'Response')):
        raise ValueError('The passed type is not a service')
    return cls


def _call(args) -> int:
    import rclpy
    if args.rate is not None and args.rate <= 0:
        raise ValueError('rate must be greater than zero')
    cls = service_class(args.service_type)
    try:
        values = yaml.safe_load(args.values)
    except yaml.YAMLError as error:
        raise ValueError(f'the passed values need to be a dictionary in YAML format: {error}') from None
    with graph.cli_node() as node:
        request = msg_yaml.set_fields(cls.Request(), values, clock=node.get_clock)
        client = node.create_client(cls, args.service_name)
        if not client.service_is_ready():
            print('waiting for service to become available...', flush=True)
            client.wait_for_service()
        while rclpy.ok():
            print(f'requester: making request: {request!r}\n', flush=True)
            last_call = time.monotonic()
            future = client.call_async(request)
            rclpy.spin_until_future_complete(node, future)
            print(f'response:\n{future.result()!r}\n', flush=True)
            if args.rate is None:
                break
            time.sleep(max(0.0, last_call + 1.0 / args.rate - time.monotonic()))
    return 0
