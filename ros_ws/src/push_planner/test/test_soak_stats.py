"""The soak's /proc readings and growth figures (no ROS)."""
import os
import subprocess
import sys
import threading

import pytest

from push_planner.bench.soak import growth, node_pids, process_stats, rss_slope


def test_process_stats_see_threads_and_descriptors_of_this_process():
    before = process_stats(os.getpid())
    stop = threading.Event()
    worker = threading.Thread(target=stop.wait)
    worker.start()
    with open(__file__) as _f:
        during = process_stats(os.getpid())
    stop.set()
    worker.join()
    assert during['threads'] == before['threads'] + 1 and during['fds'] == before['fds'] + 1
    assert before['rss_kb'] > 1000


def test_node_pids_names_children_by_their_executable(tmp_path):
    exe = tmp_path / 'planner'
    exe.write_text('import time\ntime.sleep(30)\n')
    parent = subprocess.Popen([sys.executable, '-c', 'import subprocess, sys, time\n'
                               f'p = subprocess.Popen([sys.executable, {str(exe)!r}])\n'
                               'time.sleep(30)'])
    try:
        for _ in range(100):
            pids = node_pids(parent.pid)
            if pids:
                break
            threading.Event().wait(0.05)
        assert set(pids) == {'planner'}
    finally:
        for pid in node_pids(parent.pid).values():
            os.kill(pid, 9)
        parent.kill()
        parent.wait()


def test_growth_is_relative_per_node_and_reading():
    before = {'sim': {'rss_kb': 1000, 'threads': 10, 'fds': 20}}
    after = {'sim': {'rss_kb': 1100, 'threads': 10, 'fds': 15}}
    assert growth(before, after) == {'sim': {'rss_kb': 0.1, 'threads': 0.0, 'fds': -0.25}}


def test_rss_slope_is_the_leak_rate_and_zero_on_a_plateau():
    trace = [{'sim': 1000 + 8 * k, 'ppe': 500} for k in range(20)]
    slope = rss_slope(trace)
    assert slope['sim'] == pytest.approx(8.0) and slope['ppe'] == pytest.approx(0.0, abs=1e-9)
    assert rss_slope(trace[:1]) == {}
