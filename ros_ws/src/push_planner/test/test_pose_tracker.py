"""PoseTracker: a continuous yaw from mask to mask, a new track on a reset or another object."""
import math

import cv2
import numpy as np
import pytest

from push_perception.geometry import CameraModel, MaskState, mask_state
from push_planner.planning.orientation import YawTracker, symmetry_order
from push_planner.planning.pose_tracker import PoseTracker

K = np.array([[500.0, 0, 127.5], [0, 500.0, 127.5], [0, 0, 1]])
L_SHAPE = np.array([[0.0, 0.0], [0.08, 0.0], [0.08, 0.03], [0.03, 0.03], [0.03, 0.07], [0.0, 0.07]])
RECT = np.array([[-0.05, -0.02], [0.05, -0.02], [0.05, 0.02], [-0.05, 0.02]])
CAMERA = CameraModel(K, 256, 256, (0.0, 0.0, 1.5), (1.0, 0.0, 0.0, 0.0))


def observe(poly, x, y, yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    placed = (poly - poly.mean(axis=0)) @ np.array([[c, s], [-s, c]]) + (x, y)
    mask = np.zeros((CAMERA.height, CAMERA.width), np.uint8)
    uv = CAMERA.table_to_pixels(placed)
    cv2.fillPoly(mask, [np.round(uv * 16).astype(np.int32)], 255, cv2.LINE_8, shift=4)
    return mask, mask_state(mask, CAMERA)


def feed(tracker, poly, x, y, yaw):
    return tracker.update(*observe(poly, x, y, yaw), CAMERA)


def test_first_mask_is_yaw_zero():
    mask, state = observe(L_SHAPE, 0.05, -0.02, 0.7)
    pose = PoseTracker().update(mask, state, CAMERA)
    assert (pose.yaw, pose.track, pose.reason) == (0.0, 1, 'first mask')
    assert (pose.x, pose.y) == tuple(state.vcom)


def test_yaw_follows_a_long_turn_continuously():
    tracker = PoseTracker()
    for k in range(13):                              # 0 .. 240 deg in steps of 20, drifting in x
        pose = feed(tracker, L_SHAPE, -0.05 + 0.01 * k, 0.0, 0.3 + math.radians(20 * k))
        assert pose.track == 1, pose.reason
    assert math.degrees(pose.yaw) == pytest.approx(240.0, abs=2.0)


def test_a_symmetric_shape_turns_the_short_way_each_step():
    tracker = PoseTracker()
    for k in range(10):                              # 0 .. 162 deg: the 180 deg twin is never taken
        pose = feed(tracker, RECT, 0.0, 0.0, math.radians(18 * k))
    assert pose.ambiguous and math.degrees(pose.yaw) == pytest.approx(162.0, abs=2.0)


def test_the_same_mask_again_keeps_the_pose():
    tracker = PoseTracker()
    feed(tracker, L_SHAPE, 0.0, 0.0, 0.0)
    turned = feed(tracker, L_SHAPE, 0.0, 0.0, 0.5)
    assert feed(tracker, L_SHAPE, 0.0, 0.0, 0.5) == turned


@pytest.mark.parametrize('poly, x, yaw, why', [
    (L_SHAPE, 0.20, 0.1, 'jumped'),                  # the driver moved it 20 cm: a reset
    (L_SHAPE, 0.02, 1.8, 'turned'),                  # 100 deg between two masks: a reset
    (RECT, 0.02, 0.0, 'another shape'),              # another object of about the same area
    (L_SHAPE * 1.3, 0.02, 0.2, 'area changed'),      # a bigger one of the same shape
])
def test_a_reset_or_another_object_starts_a_new_track(poly, x, yaw, why):
    tracker = PoseTracker()
    feed(tracker, L_SHAPE, 0.0, 0.0, 0.0)
    feed(tracker, L_SHAPE, 0.01, 0.0, 0.2)
    pose = feed(tracker, poly, x, 0.0, yaw)
    assert pose.track == 2 and pose.yaw == 0.0 and why in pose.reason
    again = feed(tracker, poly, x, 0.0, yaw + 0.3)   # yaw counts from the new reference
    assert again.track == 2 and again.yaw == pytest.approx(0.3, abs=math.radians(2))


def test_an_invalid_mask_keeps_the_track():
    tracker = PoseTracker()
    feed(tracker, L_SHAPE, 0.0, 0.0, 0.0)
    assert tracker.update(np.zeros((256, 256), np.uint8), MaskState(False, 'empty mask', 0), CAMERA) is None
    pose = feed(tracker, L_SHAPE, 0.0, 0.0, 0.4)
    assert pose.track == 1 and pose.yaw == pytest.approx(0.4, abs=math.radians(2))


def test_the_node_pose_and_an_episode_orientation_agree():
    """/push/object_pose's yaw and the yaw an episode tracks from its first mask (with the
    turns its forward model predicted, off by up to 15 deg) are the same computation: they
    differ only by registering against different first masks (an L of 27 x 23 pixels here,
    a registration good to about a degree each)."""
    rng = np.random.default_rng(4)
    tracker, episode, start = PoseTracker(), None, None
    yaw, x = 0.2, -0.06
    for k in range(16):
        yaw += rng.uniform(-0.5, 0.5)
        x += 0.006
        mask, state = observe(L_SHAPE, x, 0.01, yaw)
        pose = tracker.update(mask, state, CAMERA)
        assert pose.track == 1, pose.reason
        if k == 4:                                   # a goal arrives: the episode starts here
            episode, start = YawTracker(CAMERA, mask, symmetry_order(state, CAMERA)), pose.yaw
        elif episode is not None:
            predicted = (yaw - previous) + math.radians(rng.uniform(-15.0, 15.0))
            episode.update(mask, predicted)
            assert math.degrees(abs(pose.yaw - start - episode.yaw)) < 2.5, k
        previous = yaw
