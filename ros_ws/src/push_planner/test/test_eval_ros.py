"""The evaluator's node-graph path (`--compare-paths`): sim, perception, PPE, planner over DDS."""
import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import pytest
import torch

from push_planner.models.cap import CAP
from push_planner.evaluation.evaluate import main
from push_planner.models.fde import FDE
from push_planner.models.ppe import PPE
from push_planner.models.weights import save_model

SRC = pathlib.Path(__file__).resolve().parents[3]
BOX = """objects:
  - {name: box, shape: polygon, vertices: [[0.0, 0.0], [0.08, 0.0], [0.08, 0.05], [0.0, 0.05]],
     height: 0.04, mass: 0.3, friction: 0.5, pcom: random}
"""
pytestmark = pytest.mark.spread      # each test on a domain of its own


def _models_and_box(tmp_path, monkeypatch) -> None:
    """Untrained CAP, FDE and PPE and the box library in tmp_path; the nodes import this source."""
    for name, model in (('cap', CAP()), ('fde', FDE()), ('ppe', PPE())):
        save_model(model, tmp_path / f'{name}.pt', {}, {'note': 'untrained, for tests'}, {})
    (tmp_path / 'box.yaml').write_text(BOX)
    path = os.pathsep.join([str(SRC / p) for p in ('push_perception', 'push_planner', 'push_sim')]
                           + [os.environ.get('PYTHONPATH', '')])
    monkeypatch.setenv('PYTHONPATH', path)


@pytest.mark.ros
@pytest.mark.timeout(240)
def test_compare_paths_runs_the_same_goal_through_both(tmp_path, monkeypatch):
    torch.manual_seed(0)
    _models_and_box(tmp_path, monkeypatch)
    out = tmp_path / 'cmp'
    rc = main(['--objects', str(tmp_path / 'box.yaml'), '--models-dir', str(tmp_path),
               '--trials', '1', '--candidates', '40', '--compare-paths', '1', '--domain-id', '71',
               '--set', 'stage1_max_steps=3', '--set', 'stage2_max_steps=3',   # short episodes
               '--out', str(out), '--quiet'])
    assert rc == 0
    report = json.loads((out / 'compare.json').read_text())
    row = report['trials'][0]
    assert report['n'] == 1
    assert report['agreement'] == float(row['success_fast'] == row['success_ros'])
    assert row['goal_fast'] == pytest.approx(row['goal_ros'], abs=1e-6)      # same trial, same goal
    for side in ('fast', 'ros'):
        assert row[f'pushes_{side}'] > 0 and row[f'reason_{side}']
        assert 0 <= row[f'stage2_steps_{side}'] <= 26


@pytest.mark.ros
@pytest.mark.timeout(120)
def test_a_graph_already_on_the_domain_is_refused(tmp_path, monkeypatch):
    """Nodes left on the domain (e.g. by a killed run) would mix their pushes and statuses with
    the runner's: it refuses to start and names what it found (after 1 s here: the stray stays)."""
    import rclpy
    from push_msgs.msg import PlannerStatus
    from push_planner.evaluation import trials
    from push_planner.evaluation.trials import RosTrialRunner
    from push_sim.objects import load_objects
    monkeypatch.setattr(trials, 'FOREIGN_GRAPH_LEAVE', 1.0)
    (tmp_path / 'box.yaml').write_text(BOX)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=72)
    stray = rclpy.create_node('stray_planner', context=context)
    stray.create_publisher(PlannerStatus, '/push/status', 10)
    try:
        with pytest.raises(RuntimeError, match='ROS domain 72 already has publishers of /push/status'):
            RosTrialRunner(load_objects(tmp_path / 'box.yaml'), 72, tmp_path, {})
    finally:
        stray.destroy_node()
        context.try_shutdown()


RUNNER = """
import sys, time
from push_planner.evaluation.trials import RosTrialRunner
from push_sim.objects import load_objects
runner = RosTrialRunner(load_objects(sys.argv[1]), int(sys.argv[2]), sys.argv[3], {})
print('up', flush=True)
time.sleep(300)
"""


def _children(pid: int) -> list[int]:
    out = []
    for task in os.listdir(f'/proc/{pid}/task'):
        with open(f'/proc/{pid}/task/{task}/children') as f:
            out += [int(c) for c in f.read().split()]
    return out


def _running(pid: int) -> bool:
    try:
        with open(f'/proc/{pid}/stat') as f:
            return f.read().rsplit(')', 1)[1].split()[0] != 'Z'
    except FileNotFoundError:
        return False


@pytest.mark.ros
@pytest.mark.timeout(180)
def test_the_nodes_stop_when_the_evaluator_is_killed(tmp_path, monkeypatch):
    """SIGKILL leaves the evaluator no chance to stop its nodes; they stop themselves (each runs
    through stop_with_parent), so the domain is free for the next run."""
    _models_and_box(tmp_path, monkeypatch)
    runner = subprocess.Popen([sys.executable, '-c', RUNNER, str(tmp_path / 'box.yaml'), '74', str(tmp_path)],
                              stdout=subprocess.PIPE, text=True)
    nodes = []
    try:
        assert runner.stdout.readline().strip() == 'up', 'the node graph did not come up'
        nodes = _children(runner.pid)
        assert len(nodes) == 4 and all(_running(p) for p in nodes)
        runner.send_signal(signal.SIGKILL)
        runner.wait(10)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and any(_running(p) for p in nodes):
            time.sleep(0.1)
        assert not [p for p in nodes if _running(p)], 'nodes outlived the killed evaluator'
    finally:
        runner.kill()
        runner.wait(10)
        for pid in nodes:
            if _running(pid):
                os.kill(pid, signal.SIGKILL)
