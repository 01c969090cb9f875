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
        for name in graph.node_names(node, include_hidden=args.all):
            print(name)
    return 0
