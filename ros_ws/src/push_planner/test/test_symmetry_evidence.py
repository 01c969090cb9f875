"""The yaw tracker's symmetry evidence: masks after the first refute a symmetry the shape lacks."""
import math

import numpy as np
import pytest

from push_planner.planning.orientation import YawTracker

from synthetic_masks import place, polygon_mask, top_camera

BOX = np.array([[-0.06, -0.02], [0.06, -0.02], [0.06, 0.02], [-0.06, 0.02]])
TRAPEZOID = np.array([[-0.045, -0.025], [0.045, -0.025], [0.04, 0.025], [-0.04, 0.025]])
SQUARE = np.array([[-0.035, -0.035], [0.035, -0.035], [0.035, 0.035], [-0.035, 0.035]])
NEAR_SQUARE = np.array([[-0.035, -0.031], [0.035, -0.031], [0.035, 0.031], [-0.035, 0.031]])
POSES = [(0.01 * k, -0.012 * k, math.radians(17 * k)) for k in range(1, 9)]


@pytest.fixture(scope='module')
def camera():
    return top_camera()


def tracked(camera, poly, order: int, poses=POSES) -> YawTracker:
    """A tracker started on the polygon at the origin with the given order, fed the first mask and
    then the polygon at each pose (17 deg further each, as predicted)."""
    first = polygon_mask(camera, place(poly, 0.0, 0.0, 0.0))
    tracker = YawTracker(camera, first, order)
    tracker.update(first)
    for pose in poses:
        tracker.update(polygon_mask(camera, place(poly, *pose)), math.radians(17))
    return tracker


def test_a_near_symmetric_shape_loses_the_symmetry_it_was_given(camera):
    """A trapezoid taken as order 2 overlaps the first mask worse at yaw + 180 deg on every mask."""
    tracker = tracked(camera, TRAPEZOID, 2)
    assert (tracker.detected_order, tracker.order) == (2, 1)
    assert tracker.yaw == pytest.approx(POSES[-1][2], abs=math.radians(2))


@pytest.mark.parametrize('poly, order', [(BOX, 2), (SQUARE, 4)])
def test_a_symmetric_shape_keeps_its_order(camera, poly, order):
    assert tracked(camera, poly, order).order == order


def test_an_almost_square_rectangle_falls_to_order_2_not_1(camera):
    """Taken as order 4, its 90-deg turns are refuted, its 180-deg turn is not."""
    assert tracked(camera, NEAR_SQUARE, 4).order == 2


def test_the_first_mask_is_no_evidence(camera):
    """Registered against itself, the first mask fits perfectly at yaw 0 and only as well as the
    shape allows at 180 deg, whatever its symmetry: it must not count."""
    tracker = tracked(camera, TRAPEZOID, 2, poses=[])
    assert tracker.order == 2


def test_evidence_keeps_counting_after_the_order_fell_to_1(camera):
    """A box taken as order 2, refuted by one odd mask, gets its order back from the masks after."""
    first = polygon_mask(camera, place(BOX, 0.0, 0.0, 0.0))
    tracker = YawTracker(camera, first, 2)
    tracker.update(first)
    tracker._gap_sum[0], tracker._gaps = 0.1, 1         # as if one mask fit 0.1 worse at 180 deg
    tracker.update(polygon_mask(camera, place(BOX, 0.01, 0.0, 0.0)))
    assert tracker.order == 1
    for pose in POSES:
        tracker.update(polygon_mask(camera, place(BOX, *pose)), math.radians(17))
    assert tracker.order == 2
