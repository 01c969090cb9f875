"""The planner node's episode worker survives an unexpected exception: the episode ends FAILED with
the exception's message and the next goal is served (the node in-process, untrained models)."""
import threading

import pytest
import rclpy

from push_planner.models.cap import CAP
from push_planner.models.fde import FDE
from push_planner.models.weights import save_model
from push_planner.nodes import planner_node
from push_planner.planning.causes import CAUSE_INTERNAL_ERROR, CAUSE_NONE
from push_planner.planning.goal import Goal
from push_planner.planning.goal_requests import FAILED, SUCCEEDED, GoalRequest

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]


@pytest.fixture
def planner(tmp_path, monkeypatch):
    for name, model in (('cap', CAP()), ('fde', FDE())):
        save_model(model, tmp_path / f'{name}.pt', {}, {'note': 'untrained, for tests'}, {})
    monkeypatch.setenv('PUSH_MODELS_DIR', str(tmp_path))
    monkeypatch.setattr(planner_node, 'waiting_for', lambda *_: [])    # no graph needed to start
    calls = []

    def run(self, request):
        calls.append(request.goal_id)
        if len(calls) == 1:
            raise ZeroDivisionError('injected in the first episode')
        self._finish(request, SUCCEEDED, CAUSE_NONE, 'the second episode ran')
    monkeypatch.setattr(planner_node.Planner, '_run', run)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=230)
    # the node below takes the default context: give it this test's
    monkeypatch.setattr(rclpy.node.Node, '__init__', _in_context(rclpy.node.Node.__init__, context))
    node = planner_node.Planner()
    try:
        yield node, calls
    finally:
        node.destroy_node()
        context.try_shutdown()


def _in_context(init, context):
    def wrapped(self, name, **kwargs):
        kwargs.setdefault('context', context)
        init(self, name, **kwargs)
    return wrapped


def test_an_exception_in_an_episode_fails_it_and_the_worker_serves_the_next_goal(planner):
    node, calls = planner
    first = GoalRequest(Goal(0.1, 0.0, 0.0))
    node.submit(first, 'table')
    assert first.done.wait(20.0), 'the first goal never ended'
    assert first.outcome == FAILED
    assert first.reason == 'internal error: ZeroDivisionError: injected in the first episode'
    assert first.cause == CAUSE_INTERNAL_ERROR
    second = GoalRequest(Goal(0.0, 0.1, 0.0))
    node.submit(second, 'table')
    assert second.done.wait(20.0), 'the worker died with the first episode'
    assert (second.outcome, calls) == (SUCCEEDED, [1, 2])
    assert node._worker.is_alive() and threading.active_count() > 1
