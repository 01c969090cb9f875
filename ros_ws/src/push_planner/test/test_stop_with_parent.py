"""A guarded child gets SIGINT when its launcher dies, even by SIGKILL (Linux)."""
import os
import subprocess
import sys
import time

import pytest

from push_planner.nodes.stop_with_parent import guarded, main

CHILD = """
import pathlib, signal, sys, time
flag = pathlib.Path(sys.argv[1])
def stop(*_):
    flag.write_text('stopped by SIGINT')
    sys.exit(0)
signal.signal(signal.SIGINT, stop)
flag.write_text('ready')
while True:
    time.sleep(0.05)
"""

LAUNCHER = """
import subprocess, sys, time
from push_planner.nodes.stop_with_parent import guarded
child = subprocess.Popen(guarded([sys.executable, '-c', sys.argv[1], sys.argv[2]]))
print(child.pid, flush=True)
time.sleep(120)
"""


def _wait(predicate, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.05)
    return predicate()


def _alive(pid: int) -> bool:
    try:
        with open(f'/proc/{pid}/stat') as f:
            return f.read().rsplit(')', 1)[1].split()[0] != 'Z'     # a zombie has exited
    except FileNotFoundError:
        return False


@pytest.mark.skipif(not sys.platform.startswith('linux'), reason='parent-death signal is Linux only')
@pytest.mark.timeout(60)
def test_a_guarded_child_is_stopped_when_its_launcher_is_killed(tmp_path):
    flag = tmp_path / 'flag'
    launcher = subprocess.Popen([sys.executable, '-c', LAUNCHER, CHILD, str(flag)], stdout=subprocess.PIPE,
                                text=True)
    child = None
    try:
        child = int(launcher.stdout.readline())
        assert _wait(lambda: flag.exists() and flag.read_text() == 'ready', 20), 'child did not start'
        assert _alive(child)
        launcher.kill()                                     # SIGKILL: the launcher cleans up nothing
        launcher.wait(10)
        assert _wait(lambda: not _alive(child), 10), 'the child outlived its launcher'
        assert flag.read_text() == 'stopped by SIGINT'
    finally:
        launcher.kill()
        launcher.wait(10)
        if child is not None and _alive(child):             # an orphan left by a failed guard
            os.kill(child, 9)


def test_the_child_does_not_start_when_its_launcher_is_already_gone(tmp_path):
    flag = tmp_path / 'ran'
    proc = subprocess.run([sys.executable, '-m', 'push_planner.nodes.stop_with_parent', '1',   # not its parent
                           sys.executable, '-c', f'open({str(flag)!r}, "w")'],
                          capture_output=True, text=True, timeout=30)
    assert proc.returncode == 1 and 'launcher 1 is gone' in proc.stderr
    assert not flag.exists()


def test_guarded_runs_the_command_through_the_guard_with_this_pid():
    cmd = guarded(['sim_node', '--ros-args'])
    assert cmd[1:4] == ['-m', 'push_planner.nodes.stop_with_parent', str(os.getpid())]
    assert cmd[4:] == ['sim_node', '--ros-args']
    assert main(['not-a-pid', 'true']) == 2
