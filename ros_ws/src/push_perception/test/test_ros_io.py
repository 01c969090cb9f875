"""mask <-> Image round trip, its rejections, and the CameraModel built from messages."""
import numpy as np
import pytest
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped

from perception_synthetic import K, L_SHAPE, camera, place, polygon_mask
from push_perception.geometry import mask_state
from push_perception.perception_node import state_to_msg
from push_perception.ros_io import (CameraTracker, camera_info_msg, camera_model_from_msgs, image_to_mask,
                                    image_to_rgb, rgb_to_image,
                                    mask_to_image, state_from_msg)


def test_mask_round_trip_keeps_every_pixel():
    rng = np.random.default_rng(0)
    mask = np.where(rng.random((48, 64)) > 0.5, 255, 0).astype(np.uint8)
    msg = mask_to_image(mask, Time(sec=3, nanosec=7))
    assert (msg.encoding, msg.width, msg.height, msg.step) == ('mono8', 64, 48, 64)
    assert msg.header.stamp.sec == 3 and msg.header.frame_id == 'camera_optical'
    back = image_to_mask(msg)
    assert back.dtype == np.uint8 and np.array_equal(back, mask)
    assert np.array_equal(image_to_mask(mask_to_image(mask > 0, Time())), mask)


def test_rgb_round_trip_and_rejections():
    rgb = np.random.default_rng(0).integers(0, 256, (5, 7, 3), dtype=np.uint8)
    msg = rgb_to_image(rgb, Time(sec=3))
    assert (msg.encoding, msg.step, msg.header.stamp.sec) == ('rgb8', 21, 3)
    np.testing.assert_array_equal(image_to_rgb(msg), rgb)
    msg.data = bytes(msg.data)[:-1]
    with pytest.raises(ValueError, match='cannot hold'):
        image_to_rgb(msg)
    with pytest.raises(ValueError, match='rgb8'):
        image_to_rgb(rgb_to_image(rgb, Time()).__class__(encoding='mono8'))
    with pytest.raises(ValueError, match='uint8'):
        rgb_to_image(rgb.astype(float), Time())


def test_padded_rows_are_cropped():
    msg = mask_to_image(np.full((2, 3), 255, np.uint8), Time())
    msg.step = 4
    msg.data = bytes([255, 255, 255, 9, 0, 255, 0, 9])
    np.testing.assert_array_equal(image_to_mask(msg), [[255, 255, 255], [0, 255, 0]])


def test_bad_images_are_rejected_with_a_reason():
    msg = mask_to_image(np.zeros((4, 5), np.uint8), Time())
    msg.encoding = 'rgb8'
    with pytest.raises(ValueError, match='encoding must be mono8'):
        image_to_mask(msg)
    msg = mask_to_image(np.zeros((4, 5), np.uint8), Time())
    msg.height = 6
    with pytest.raises(ValueError, match='expected step\\*height'):
        image_to_mask(msg)
    msg.height, msg.width = 0, 0
    with pytest.raises(ValueError, match='empty'):
        image_to_mask(msg)
    with pytest.raises(ValueError, match='2-D'):
        mask_to_image(np.zeros((2, 2, 3), np.uint8), Time())


def test_camera_model_from_messages_matches_the_direct_one():
    pose = PoseStamped()
    pose.header.frame_id = 'table'
    pose.pose.position.z = 1.5
    pose.pose.orientation.x, pose.pose.orientation.w = 1.0, 0.0
    cam = camera_model_from_msgs(camera_info_msg(K, 256, 256, Time()), pose, 0.02)
    np.testing.assert_allclose(cam.H_table_from_pix, camera().H_table_from_pix, atol=1e-12)


def test_state_message_carries_the_geometry():
    cam = camera()
    s = mask_state(polygon_mask(cam, place(L_SHAPE, 0.02, -0.01, 0.3)), cam)
    msg = state_to_msg(s, mask_to_image(np.zeros((1, 1), np.uint8), Time(sec=5)).header)
    assert msg.valid and msg.header.frame_id == 'table' and msg.header.stamp.sec == 5
    assert (msg.vcom.x, msg.vcom.y) == pytest.approx(tuple(s.vcom))
    assert len(msg.contour) == len(msg.normals) == len(s.contour)
    assert msg.normals[0].x == pytest.approx(s.normals[0, 0])


@pytest.mark.parametrize('field, value', [('area', 0.0), ('area', float('nan')),
                                          ('vcom_u', float('inf'))])
def test_a_state_message_with_no_area_or_a_non_finite_value_is_invalid(field, value):
    cam = camera()
    s = mask_state(polygon_mask(cam, place(L_SHAPE, 0.02, -0.01, 0.3)), cam)
    msg = state_to_msg(s, mask_to_image(np.zeros((1, 1), np.uint8), Time(sec=5)).header)
    assert state_from_msg(msg).valid
    setattr(msg, field, value)
    state = state_from_msg(msg)
    assert not state.valid and 'non-finite value or an area' in state.reason


def test_camera_tracker_needs_both_messages_and_a_table_pose():
    tracker = CameraTracker(plane_height=0.02)
    assert tracker.missing() == 'camera_info and camera_pose' and tracker.model is None
    assert tracker.update_info(camera_info_msg(K, 256, 256, Time())) == ''
    assert tracker.missing() == 'camera_pose'
    pose = PoseStamped()
    pose.header.frame_id = 'map'
    pose.pose.position.z, pose.pose.orientation.x, pose.pose.orientation.w = 1.5, 1.0, 0.0
    assert "frame 'map'" in tracker.update_pose(pose) and tracker.model is None
    pose.header.frame_id = 'table'
    assert tracker.update_pose(pose) == '' and tracker.missing() == ''
    assert tracker.model.table_to_pixels([[0.0, 0.0]])[0] == pytest.approx([127.5, 127.5])
    pose.pose.position.z = 0.0                                     # below the table plane
    assert 'rejected' in tracker.update_pose(pose)
