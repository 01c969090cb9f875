"""Footprint geometry: areas, centroids, convex decomposition."""
import numpy as np
import pytest

from push_sim import shapes

L_BLOCK = np.array([[0.0, 0.0], [0.08, 0.0], [0.08, 0.03], [0.03, 0.03], [0.03, 0.07],
                    [0.0, 0.07]])
CROSS = np.array([[-1, -3], [1, -3], [1, -1], [3, -1], [3, 1], [1, 1], [1, 3], [-1, 3],
                  [-1, 1], [-3, 1], [-3, -1], [-1, -1]], dtype=float) * 0.01


def test_area_and_centroid_of_l():
    assert shapes.signed_area(L_BLOCK) == pytest.approx(0.08 * 0.03 + 0.03 * 0.04)
    # two rectangles: 8x3 at (4, 1.5) and 3x4 at (1.5, 5), in cm
    expected = (np.array([4.0, 1.5]) * 24 + np.array([1.5, 5.0]) * 12) / 36 * 0.01
    np.testing.assert_allclose(shapes.centroid(L_BLOCK), expected, atol=1e-12)


@pytest.mark.parametrize('poly, max_parts', [(L_BLOCK, 2), (CROSS, 4)])
def test_convex_decomposition_covers_the_polygon(poly, max_parts):
    parts = shapes.convex_decomposition(poly)
    assert 2 <= len(parts) <= max_parts
    assert all(shapes.is_convex(p) and shapes.signed_area(p) > 0 for p in parts)
    assert sum(shapes.signed_area(p) for p in parts) == pytest.approx(shapes.signed_area(poly))
    rng = np.random.default_rng(0)
    for pt in rng.uniform(poly.min(0), poly.max(0), size=(300, 2)):
        inside_parts = sum(shapes.contains(p, pt) for p in parts)
        assert inside_parts == int(shapes.contains(poly, pt))   # parts tile without overlap


def test_convex_polygon_is_one_part_and_l_is_not_convex():
    box = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    assert len(shapes.convex_decomposition(box)) == 1
    assert not shapes.is_convex(L_BLOCK)


def test_simple_polygon_check():
    bowtie = np.array([[0, 0], [1, 1], [1, 0], [0, 1]], dtype=float)
    assert not shapes.is_simple(bowtie)
    assert shapes.is_simple(CROSS)


def test_second_moments_of_a_rectangle():
    w, h = 0.12, 0.05
    rect = np.array([[0, 0], [w, 0], [w, h], [0, h]])
    ixx, iyy, ixy = shapes.second_moments(rect)
    assert ixx == pytest.approx(h * w ** 3 / 12)
    assert iyy == pytest.approx(w * h ** 3 / 12)
    assert ixy == pytest.approx(0.0, abs=1e-15)


def test_distance_and_hull():
    hull = shapes.convex_hull(L_BLOCK)
    assert len(hull) == 5 and shapes.signed_area(hull) > shapes.signed_area(L_BLOCK)
    assert shapes.distance_to_boundary(L_BLOCK, (0.09, 0.01)) == pytest.approx(0.01)
