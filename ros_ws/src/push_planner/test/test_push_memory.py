"""The push memory: object-frame residuals of the forward model, applied near the stored pushes."""
import math

import numpy as np
import pytest

from push_planner.planning.push_memory import MemoryConfig, PushMemory


def _rot(v, yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def test_an_empty_memory_keeps_the_prediction():
    pred = np.array([[0.01, 0.0, 0.1]])
    out = PushMemory().correct(pred, [[0.0, -0.03]], [[0.0, 1.0]], [0.0, 0.0], 0.0)
    assert np.array_equal(out, pred)


def test_the_same_push_again_moves_toward_what_it_did():
    memory = PushMemory(MemoryConfig(prior=0.5))
    predicted, observed = np.array([0.01, 0.0, 0.2]), np.array([0.015, 0.002, -0.1])
    memory.add([0.0, -0.03], [0.0, 1.0], [0.0, 0.0], 0.0, predicted, observed)
    out = memory.correct(predicted[None], [[0.0, -0.03]], [[0.0, 2.0]], [0.0, 0.0], 0.0)[0]
    # weight 1 against the prior 0.5: two thirds of the way to the observed change
    assert out == pytest.approx(predicted + (observed - predicted) * (1 / 1.5))


def test_a_push_far_from_every_stored_one_keeps_the_prediction():
    memory = PushMemory()
    memory.add([0.0, -0.03], [0.0, 1.0], [0.0, 0.0], 0.0, [0.01, 0.0, 0.2], [0.0, 0.0, -0.2])
    pred = np.array([[0.0, 0.01, 0.05], [0.0, 0.01, 0.05]])
    out = memory.correct(pred, [[0.03, 0.0], [0.0, -0.03]], [[-1.0, 0.0], [0.0, -1.0]], [0.0, 0.0], 0.0)
    assert out[0] == pytest.approx(pred[0], abs=1e-4)        # other contact, other direction
    assert out[1] == pytest.approx(pred[1], abs=1e-4)        # same contact, opposite direction


def test_residuals_follow_the_object_when_it_moves_and_turns():
    """A push stored at yaw 0 corrects the same push on the object after it moved and turned 90 deg."""
    memory = PushMemory()
    vcom0, contact0, direction0 = np.zeros(2), np.array([0.0, -0.03]), np.array([0.0, 1.0])
    memory.add(contact0, direction0, vcom0, 0.0, [0.0, 0.01, 0.0], [0.005, 0.01, 0.3])
    yaw, vcom = math.pi / 2, np.array([0.1, 0.2])
    contact, direction = vcom + _rot(contact0, yaw), _rot(direction0, yaw)
    out = memory.correct(np.zeros((1, 3)), [contact], [direction], vcom, yaw)[0]
    expected_xy = _rot(np.array([0.005, 0.0]), yaw) / 1.5        # the object-frame residual, turned
    assert out[:2] == pytest.approx(expected_xy, abs=1e-9)
    assert out[2] == pytest.approx(0.3 / 1.5)


def test_non_finite_or_degenerate_pushes_are_not_stored():
    memory = PushMemory()
    memory.add([0.0, 0.0], [0.0, 0.0], [0.0, 0.0], 0.0, [0.0, 0.0, 0.0], [0.0, 0.0, 0.1])
    memory.add([0.0, 0.0], [1.0, 0.0], [0.0, 0.0], 0.0, [0.0, 0.0, 0.0], [math.nan, 0.0, 0.1])
    assert len(memory) == 0


def test_only_the_newest_pushes_are_kept():
    memory = PushMemory(MemoryConfig(size=3))
    for k in range(5):
        memory.add([0.0, -0.03], [0.0, 1.0], [0.0, 0.0], 0.0, [0.0, 0.0, 0.0], [0.0, 0.0, 0.1 * k])
    assert len(memory) == 3
    out = memory.correct(np.zeros((1, 3)), [[0.0, -0.03]], [[0.0, 1.0]], [0.0, 0.0], 0.0)[0]
    assert out[2] == pytest.approx((0.2 + 0.3 + 0.4) / (0.5 + 3))
