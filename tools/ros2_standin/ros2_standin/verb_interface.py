"""`ros2 interface show TYPE`: the definition, nested types expanded and indented by a tab."""
from ros2_standin import ament

HELP = 'Show information about ROS interfaces'
PRIMITIVES = {'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
              'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'}


def add_arguments(parser) -> None:
    verbs = parser.add_subparsers(dest='verb', metavar='Commands', required=True)
    p = verbs.add_parser('show', help='Output the interface definition')
    p.add_argument('type', help="e.g. 'push_msgs/msg/PushCommand'")
    p.set_defaults(main=_show)


def _split(type_name: str):
    parts = type_name.strip('/').split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    if len(parts) != 3 or parts[1] not in ('msg', 'srv', 'action'):
        raise ValueError(f"invalid interface type '{type_name}'")
    return parts


def _lines(package: str, kind: str, name: str, indent: str, seen: tuple) -> list[str]:
    out = []
    for line in ament.interface_file(package, kind, name).read_text().splitlines():
        out.append(indent + line)
        field_type = line.split('#')[0].split()[:1]
        if not field_type or '=' in line.split('#')[0]:
            continue
        base = field_type[0].split('[')[0].split('<')[0]
        if base in PRIMITIVES or base == '---':
            continue
        ref = base.split('/') if '/' in base else [package, base]
        ref_pkg, ref_name = ref[0], ref[-1]
        if (ref_pkg, ref_name) not in seen:
            out.extend(_lines(ref_pkg, 'msg', ref_name, indent + '\t', seen + ((ref_pkg, ref_name),)))
    return out


def _show(args) -> int:
    package, kind, name = _split(args.type)
    print('\n'.join(_lines(package, kind, name, '', ((package, name),))))
    return 0
