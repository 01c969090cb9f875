"""Every entry point refuses what it does not know (exit 2 and the argument named) and ignores
only the ROS arguments. Each runs in-process as its console script runs it (the packages' entry
point, sys.argv); one goes through `ros2 run` as a user types it."""
import shutil
import subprocess
import sys
from importlib.metadata import distribution

import pytest

ROS2 = shutil.which('ros2')
ENTRY_POINTS = [('push_planner', 'demo'), ('push_planner', 'bringup'), ('push_sim', 'datagen'),
                ('push_planner', 'evaluate'), ('push_sim', 'bench'), ('push_planner', 'bench_planner'),
                ('push_planner', 'record'), ('push_planner', 'replay'), ('push_planner', 'render_bag')]
POSITIONAL = {'replay': ['some_bag'], 'render_bag': ['some_bag']}


def _run_console_script(package, executable, args, monkeypatch) -> int:
    """The exit code of the console script `executable` of `package` with arguments `args`."""
    entry = next(e for e in distribution(package).entry_points
                 if e.group == 'console_scripts' and e.name == executable)
    monkeypatch.setattr(sys, 'argv', [executable, *args])
    with pytest.raises(SystemExit) as stopped:
        entry.load()()
    return stopped.value.code


@pytest.mark.parametrize('package', sorted({p for p, _ in ENTRY_POINTS}))
def test_ros2_run_finds_every_executable(package):
    listed = subprocess.run([ROS2, 'pkg', 'executables', package], capture_output=True, text=True,
                            timeout=60)
    assert listed.returncode == 0, listed.stderr
    for p, executable in ENTRY_POINTS:
        assert p != package or f'{package} {executable}' in listed.stdout.splitlines()


@pytest.mark.parametrize('package, executable', ENTRY_POINTS)
def test_a_misspelt_option_fails(package, executable, monkeypatch, capsys):
    args = [*POSITIONAL.get(executable, []), '--recrod', 'x', '--ros-args', '-p', 'a:=1']
    assert _run_console_script(package, executable, args, monkeypatch) == 2
    assert 'unrecognized arguments: --recrod x' in capsys.readouterr().err


@pytest.mark.parametrize('package, executable', ENTRY_POINTS)
def test_help_passes_with_ros_arguments(package, executable, monkeypatch, capsys):
    assert _run_console_script(package, executable, ['--help', '--ros-args', '-p', 'a:=1'],
                               monkeypatch) == 0
    assert capsys.readouterr().out.startswith('usage:')


def test_a_misspelt_option_fails_through_ros2_run():
    result = subprocess.run([ROS2, 'run', 'push_planner', 'record', '--recrod', 'x', '--ros-args', '-p',
                             'a:=1'], capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert 'unrecognized arguments: --recrod x' in result.stderr
