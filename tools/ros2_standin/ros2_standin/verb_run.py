"""`ros2 run PKG EXE [args...]`: run an executable of a package, forward signals, keep its exit code."""
import signal
import subprocess
import sys

from ros2_standin import ament

HELP = 'Run a package specific executable'
USAGE = 'usage: ros2 run [-h] package_name executable_name [argv ...]'


def add_arguments(parser) -> None:
    parser.add_argument('package_name')
    parser.add_argument('executable_name')
    parser.add_argument('argv', nargs='*')


def main_argv(argv: list[str]) -> int:
    if argv[:1] in (['-h'], ['--help']):
        print(USAGE)
        return 0
    if len(argv) < 2:
        print(USAGE, file=sys.stderr)
        print('ros2 run: error: the following arguments are required: package_name, executable_name',
              file=sys.stderr)
        return 2
    package, name, rest = argv[0], argv[1], argv[2:]
    try:
        path = ament.executable_path(package, name)
    except LookupError as error:
        print(f'ros2 run: error: {error}', file=sys.stderr)
        return 1
    # Handlers first, so a Ctrl-C that comes while the child starts is not lost but forwarded.
    pending: list[int] = []
    child = None

    def forward(signum, _frame):
        if child is None:
            pending.append(signum)
        else:
            child.send_signal(signum)

    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, forward)
    child = subprocess.Popen([str(path), *rest])
    for signum in pending:
        child.send_signal(signum)
    code = child.wait()
    return 128 - code if code < 0 else code
