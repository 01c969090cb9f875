"""Every entry point refuses what it does not know (exit 2 and the argument named) and ignores
only the ROS arguments."""
import shutil
import subprocess

import pytest

ROS2 = shutil.which('ros2')
ENTRY_POINTS = [('push_planner', 'demo'), ('push_planner', 'bringup'), ('push_sim', 'datagen'),
                ('push_planner', 'evaluate'), ('push_sim', 'bench'), ('push_planner', 'bench_planner'),
                ('push_planner', 'record'), ('push_planner', 'replay'), ('push_planner', 'render_bag')]
POSITIONAL = {'replay': ['some_bag'], 'render_bag': ['some_bag']}


@pytest.mark.parametrize('package, executable', ENTRY_POINTS)
def test_a_misspelt_option_fails(package, executable):
    result = subprocess.run([ROS2, 'run', package, executable, *POSITIONAL.get(executable, []), '--recrod', 'x',
                             '--ros-args', '-p', 'a:=1'],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert 'unrecognized arguments: --recrod x' in result.stderr


@pytest.mark.parametrize('package, executable', ENTRY_POINTS)
def test_help_passes_with_ros_arguments(package, executable):
    result = subprocess.run([ROS2, 'run', package, executable, '--help', '--ros-args', '-p', 'a:=1'],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith('usage:')
