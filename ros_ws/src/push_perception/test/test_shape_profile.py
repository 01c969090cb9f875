import math

import cv2
import numpy as np
import pytest

from push_perception.dataset_schema import CROP_RESOLUTION, CROP_SIZE
from push_perception.shape_profile import BINS, crop_profiles, push_frame_samples


def _crop(poly_m: np.ndarray) -> np.ndarray:
    """A model crop of a polygon given in metres around the crop centre (x right, y up)."""
    c = (CROP_SIZE - 1) / 2.0
    px = np.column_stack([c + poly_m[:, 0] / CROP_RESOLUTION, c - poly_m[:, 1] / CROP_RESOLUTION])
    crop = np.zeros((CROP_SIZE, CROP_SIZE), np.uint8)
    cv2.fillPoly(crop, [np.rint(px * 16).astype(np.int32)], 1, shift=4)
    return crop


def test_a_disc_has_its_radius_on_every_ray():
    a = np.linspace(0, 2 * math.pi, 90, endpoint=False)
    profile = crop_profiles(_crop(0.04 * np.column_stack([np.cos(a), np.sin(a)])))[0]
    assert profile.shape == (BINS,)
    assert np.all(np.abs(profile - 0.04) <= CROP_RESOLUTION)


def test_a_box_reaches_its_half_length_along_x_and_half_width_along_y():
    box = np.array([[-0.06, -0.02], [0.06, -0.02], [0.06, 0.02], [-0.06, 0.02]])
    profile = crop_profiles(np.stack([_crop(box), np.zeros((CROP_SIZE, CROP_SIZE))]))
    for ray, expected in ((0, 0.06), (BINS // 4, 0.02), (BINS // 2, 0.06), (3 * BINS // 4, 0.02)):
        assert abs(profile[0, ray] - expected) <= 1.5 * CROP_RESOLUTION   # a cell and a half step
    assert np.all(profile[1] == 0.0)          # an empty crop meets nothing


def test_samples_start_at_the_push_direction_and_turn_with_the_object():
    profile = np.random.default_rng(0).uniform(0.02, 0.06, BINS).astype(np.float32)
    d = np.array([[1.0, 0.0], [0.0, 1.0]])
    s = push_frame_samples(profile, d, 4)
    assert s.shape == (2, 4)
    assert np.allclose(s[0], profile[[0, 16, 32, 48]]) and np.allclose(s[1], profile[[16, 32, 48, 0]])
    # the object turned by m rays: its profile is the old one rolled by m, read with turn = m rays
    m = 5
    turned = push_frame_samples(profile, d, 8, turn=m * 2 * math.pi / BINS)
    assert np.allclose(turned, push_frame_samples(np.roll(profile, m), d, 8), atol=1e-6)


def test_samples_interpolate_between_rays_and_take_one_profile_per_push():
    profiles = np.stack([np.zeros(BINS), np.arange(BINS, dtype=float)]).astype(np.float32)
    half_ray = math.pi / BINS
    d = np.array([[math.cos(half_ray), math.sin(half_ray)]] * 2)
    s = push_frame_samples(profiles, d, 2)
    assert np.allclose(s[0], 0.0) and np.allclose(s[1], [0.5, 32.5], atol=1e-5)


def test_non_square_crops_are_refused():
    with pytest.raises(ValueError, match='square'):
        crop_profiles(np.zeros((2, 64, 32)))
