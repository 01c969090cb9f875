"""`ros2 pkg executables [PKG]` and `ros2 pkg list`."""
from ros2_standin import ament

HELP = 'Various package related sub-commands'


def add_arguments(parser) -> None:
    verbs = parser.add_subparsers(dest='verb', metavar='Commands', required=True)
    p = verbs.add_parser('executables', help='Output a list of package specific executables')
    p.add_argument('package_name', nargs='?')
    p.add_argument('--full-path', action='store_true')
    p.set_defaults(main=_executables)
    p = verbs.add_parser('list', help='Output a list of available packages')
    p.set_defaults(main=lambda _args: print('\n'.join(sorted(ament.packages()))) or 0)


def _executables(args) -> int:
    names = [args.package_name] if args.package_name else sorted(ament.packages())
    for package in names:
        for exe in ament.executables(package):
            print(ament.executable_path(package, exe) if args.full_path else f'{package} {exe}')
    return 0
