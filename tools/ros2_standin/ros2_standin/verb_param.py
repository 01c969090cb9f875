"""`ros2 param list | get | set | dump`, through each node's parameter services."""
import array
import sys

import yaml

from ros2_standin import graph

HELP = 'Various param related sub-commands'
GET_LABELS = {   # ParameterType -> (ros2 param get's label, ParameterValue field)
    1: ('Boolean value is:', 'bool_value'),
    2: ('Integer value is:', 'integer_value'),
    3: ('Double value is:', 'double_value'),
    4: ('String value is:', 'string_value'),
    5: ('Byte values are:', 'byte_array_value'),
    6: ('Boolean values are:', 'bool_array_value'),
    7: ('Integer values are:', 'integer_array_value'),
    8: ('Double values are:', 'double_array_value'),
    9: ('String values are:', 'string_array_value'),
}


def add_arguments(parser) -> None:
    verbs = parser.add_subparsers(dest='verb', metavar='Commands', required=True)

    p = verbs.add_parser('list', help='Output a list of available parameters')
    p.add_argument('node_name', nargs='?', help='Name of the ROS node')
    p.add_argument('--include-hidden-nodes', action='store_true', help='Consider hidden nodes as well')
    p.add_argument('--param-prefixes', nargs='+', default=[], help='Only list parameters with these prefixes')
    p.add_argument('--param-type', action='store_true', help='Print parameter types with parameter names')
    p.add_argument('--spin-time', type=float, default=1.0, help='Seconds to wait for discovery')
    p.set_defaults(main=_list)

    p = verbs.add_parser('get', help='Get parameter')
    p.add_argument('node_name', help='Name of the ROS node')
    p.add_argument('parameter_name', help='Name of the parameter')
    p.add_argument('--hide-type', action='store_true', help='Hide the type information')
    _add_timeout(p)
    p.set_defaults(main=_get)

    p = verbs.add_parser('set', help='Set parameter')
    p.add_argument('node_name', help='Name of the ROS node')
    p.add_argument('parameter_name', help='Name of the parameter')
    p.add_argument('value', help='Value of the parameter, in YAML (e.g. 100, 0.5, true, text)')
    _add_timeout(p)
    p.set_defaults(main=_set)

    p = verbs.add_parser('dump', help='Show all of the parameters of a node in a YAML file format')
    p.add_argument('node_name', help='Name of the ROS node')
    _add_timeout(p)
    p.set_defaults(main=_dump)


def _add_timeout(parser) -> None:
    parser.add_argument('--timeout', metavar='N', type=float, default=5.0,
                        help='Wait for N seconds until the node becomes available (default %(default)s)')


def _node(node, args) -> str:
    """The node's absolute name, once it is in the graph; LookupError if it never shows up."""
    name = graph.absolute_name(args.node_name)
    if not graph.wait_for_node(node, name, args.timeout):
        raise LookupError('Node not found')
    return name


def _call(node, node_name: str, service: str, request, timeout: float = 5.0):
    from rcl_interfaces import srv
    srv_type = {'list_parameters': srv.ListParameters, 'get_parameters': srv.GetParameters,
                'set_parameters': srv.SetParameters, 'describe_parameters': srv.DescribeParameters}[service]
    return graph.call_service(node, srv_type, f'{node_name}/{service}', request, timeout)


def _type_string(type_id: int) -> str:
    from rcl_interfaces.msg import ParameterType
    names = {getattr(ParameterType, n): n[len('PARAMETER_'):].lower()
             for n in dir(ParameterType) if n.startswith('PARAMETER_')}
    return {'not_set': 'not set', 'byte_array': 'byte array', 'bool_array': 'boolean array',
            'integer_array': 'integer array', 'double_array': 'double array',
            'string_array': 'string array', 'bool': 'boolean'}.get(names[type_id], names[type_id])


def _list(args) -> int:
    from rcl_interfaces.srv import DescribeParameters, ListParameters
    with graph.cli_node() as node:
        if args.node_name:
            names = [graph.absolute_name(args.node_name)]
            if not graph.wait_for_node(node, names[0], max(args.spin_time, 5.0)):
                raise LookupError('Node not found')
        else:
            graph.spin_for(node, args.spin_time)
            names = graph.node_names(node, args.include_hidden_nodes)
        services = {name for name, _ in node.get_service_names_and_types()}
        for node_name in names:
            if f'{node_name}/list_parameters' not in services and not args.node_name:
                continue
            try:
                response = _call(node, node_name, 'list_parameters',
                                 ListParameters.Request(prefixes=args.param_prefixes))
            except TimeoutError as error:
                print(f"Exception while calling service of node '{node_name}': {error}", file=sys.stderr)
                continue
            params = sorted(response.result.names)
            types = {}
            if args.param_type:
                described = _call(node, node_name, 'describe_parameters',
                                  DescribeParameters.Request(names=params))
                types = {d.name: _type_string(d.type) for d in described.descriptors}
            if not args.node_name:
                print(f'{node_name}:')
            for name in params:
                print(f'  {name} (type: {types[name]})' if args.param_type else f'  {name}')
    return 0


def _get(args) -> int:
    from rcl_interfaces.srv import GetParameters
    with graph.cli_node() as node:
        node_name = _node(node, args)
        response = _call(node, node_name, 'get_parameters', GetParameters.Request(names=[args.parameter_name]))
    if not response.values or response.values[0].type not in GET_LABELS:
        print('Parameter not set.')
        return 0
    label, field = GET_LABELS[response.values[0].type]
    value = getattr(response.values[0], field)
    print(value if args.hide_type else f'{label} {value}')
    return 0


def _set(args) -> int:
    from rcl_interfaces.msg import Parameter
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import get_parameter_value
    with graph.cli_node() as node:
        node_name = _node(node, args)
        request = SetParameters.Request(parameters=[
            Parameter(name=args.parameter_name, value=get_parameter_value(string_value=args.value))])
        result = _call(node, node_name, 'set_parameters', request).results[0]
    if result.successful:
        print('Set parameter successful' + (f': {result.reason}' if result.reason else ''))
    else:
        print('Setting parameter failed' + (f': {result.reason}' if result.reason else ''),
              file=sys.stderr)
    return 0


def _insert(tree: dict, dotted: str, value) -> None:
    head, _, rest = dotted.partition('.')
    if rest:
        _insert(tree.setdefault(head, {}), rest, value)
    else:
        tree[head] = value


def _dump(args) -> int:
    from rcl_interfaces.srv import GetParameters, ListParameters
    from rclpy.parameter import parameter_value_to_python
    with graph.cli_node() as node:
        node_name = _node(node, args)
        names = sorted(_call(node, node_name, 'list_parameters', ListParameters.Request()).result.names)
        values = _call(node, node_name, 'get_parameters', GetParameters.Request(names=names)).values
    params: dict = {}
    for name, value in zip(names, values):
        python = parameter_value_to_python(value)
        _insert(params, name, list(python) if isinstance(python, array.array) else python)
    print(yaml.dump({node_name: {'ros__parameters': params}}, default_flow_style=False))
    return 0
