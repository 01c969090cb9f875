"""`ros2 node list`."""
from ros2_standin import graph

HELP = 'Various node related sub-commands'


def add_arguments(parser) -> None:
    verbs = parser.add_subparsers(dest='verb', metavar='Commands', required=True)
    p = verbs.add_parser('list', help='Output a list of available nodes')
    p.add_argument('-a', '--all', action='store_true', help='Display all nodes, hidden ones too')
    p.add_argument('--spin-time', type=float, default=1.0)
    p.set_defaults(main=_list)


def _list(args) -> int:
    with graph.cli_node() as node:
        graph.spin_for(node, args.spin_time)
        names = set()
        for name, namespace in node.get_node_names_and_namespaces():
            if name.startswith('_') and not args.all:
                continue
            names.add(namespace.rstrip('/') + '/' + name)
        for name in sorted(names):
            print(name)
    return 0
