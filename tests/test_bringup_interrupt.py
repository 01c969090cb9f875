"""Ctrl-C in bringup's terminal (SIGINT to its whole process group, as a terminal sends it) stops
every node, quietly: no traceback, no 'exception was never retrieved', while the nodes are still
importing and once the graph is up."""
import os
import shutil
import signal
import subprocess
import time

import pytest

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]
DOMAIN = 228
NOISE = ('Traceback', 'KeyboardInterrupt', 'never retrieved', 'lost sys.stderr')


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
        return True
    except ProcessLookupError:
        return False


@pytest.mark.parametrize('after', [3.0, 'graph up'])
def test_ctrl_c_stops_the_graph_quietly(after, tmp_path):
    env = dict(os.environ, ROS_DOMAIN_ID=str(DOMAIN), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1')
    log = (tmp_path / 'bringup.log').open('w+')
    proc = subprocess.Popen([shutil.which('ros2'), 'run', 'push_planner', 'bringup', '--sim-args',
                             'mode:=fast'], env=env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    try:
        if after == 'graph up':
            deadline = time.monotonic() + 90
            while time.monotonic() < deadline and 'object pose: new track' not in (tmp_path / 'bringup.log').read_text():
                time.sleep(0.5)
        else:
            time.sleep(after)
        os.killpg(proc.pid, signal.SIGINT)
        proc.wait(timeout=30)
        deadline = time.monotonic() + 15
        while _group_alive(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not _group_alive(proc.pid), 'nodes of the graph still run after Ctrl-C'
    finally:
        if _group_alive(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    output = (tmp_path / 'bringup.log').read_text()
    assert 'bringup: started sim, perception, ppe, planner' in output
    assert not [n for n in NOISE if n in output], output[-3000:]
