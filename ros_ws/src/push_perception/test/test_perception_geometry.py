"""Geometry library against synthetic masks with known answers."""

import numpy as np
import pytest

from perception_synthetic import (L_SHAPE, RECT, SQUARE, TRIANGLE, camera, centroid, disk_mask,
                                  place, polygon_mask)
from push_perception.geometry import (CameraModel, clear_starts, fde_features, first_contacts, mask_state,
                                      push_end, relative_pose, table_crop, transform_mask)

CAM = camera()
PIX = 1.48 / 500  # metres per pixel on the plane z = 0.02


def seg_dist(points, poly):
    """Distance of each point to the polygon boundary."""
    a, b = poly, np.roll(poly, -1, axis=0)
    ab = b - a
    t = np.clip(np.einsum('nmk,mk->nm', points[:, None] - a, ab) / (ab ** 2).sum(1), 0, 1)
    closest = a + t[..., None] * ab
    return np.linalg.norm(points[:, None] - closest, axis=2).min(axis=1)


def test_camera_maps_centre_and_axes():
    xy = CAM.pixels_to_table([[127.5, 127.5], [128.5, 127.5], [127.5, 128.5]])
    np.testing.assert_allclose(xy[0], [0, 0], atol=1e-12)
    np.testing.assert_allclose(xy[1] - xy[0], [PIX, 0], atol=1e-9)      # +u is table +x
    np.testing.assert_allclose(xy[2] - xy[0], [0, -PIX], atol=1e-9)     # +v is table -y
    pts = np.random.default_rng(0).uniform(-0.3, 0.3, (20, 2))
    np.testing.assert_allclose(CAM.pixels_to_table(CAM.table_to_pixels(pts)), pts, atol=1e-12)


def test_camera_rejects_a_camera_below_the_plane():
    with pytest.raises(ValueError):
        camera(plane_height=2.0)


def test_camera_rejects_far_or_degenerate_poses():
    down = (1.0, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match='more than 100.0 m from the table origin'):
        CameraModel(CAM.K, 256, 256, (0.0, 0.0, 3e16), down)
    with pytest.raises(ValueError, match='is not a rotation'):
        CameraModel(CAM.K, 256, 256, (0.0, 0.0, 1.5), (float('nan'), 0.0, 0.0, 1.0))


def test_a_camera_that_blows_the_mask_up_gives_an_invalid_state():
    """fx = 1e-6 px/m-ish: a pixel covers kilometres, so the outline is implausibly long."""
    K = CAM.K.copy()
    K[0, 0] = K[1, 1] = 1e-6
    huge = CameraModel(K, 256, 256, (0.0, 0.0, 1.5), (1.0, 0.0, 0.0, 0.0))
    s = mask_state(polygon_mask(CAM, place(L_SHAPE, 0.0, 0.0, 0.0)), huge)
    assert not s.valid and 'camera model implausible' in s.reason


@pytest.mark.parametrize('shape,pose', [
    (RECT, (0.05, -0.03, 0.5)), (TRIANGLE, (-0.1, 0.08, 2.0)), (L_SHAPE, (0.0, 0.0, -1.0)),
    (SQUARE, (0.12, 0.1, 0.3))])
def test_vcom_area_and_contour_of_polygons(shape, pose):
    poly = place(shape, *pose)
    s = mask_state(polygon_mask(CAM, poly), CAM)
    assert s.valid and s.reason == '' and s.blob_count == 1
    assert np.linalg.norm(s.vcom - centroid(poly)) < 0.5 * PIX
    true_area = abs(np.dot(poly[:, 0], np.roll(poly[:, 1], -1)) - np.dot(np.roll(poly[:, 0], -1), poly[:, 1])) / 2
    assert s.area == pytest.approx(true_area, rel=0.04)
    np.testing.assert_allclose(CAM.pixels_to_table(s.vcom_px[None])[0], s.vcom, atol=1e-9)
    x, y = s.contour[:, 0], s.contour[:, 1]
    assert np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y) > 0            # CCW
    spacing = np.linalg.norm(np.diff(s.contour, axis=0), axis=1)
    assert 0.002 < spacing.mean() < 0.004 and spacing.max() < 0.006
    assert seg_dist(s.contour, poly).max() < 0.8 * PIX                           # on the outline
    np.testing.assert_allclose(np.linalg.norm(s.normals, axis=1), 1.0)


def angle_deg(a, b):
    return np.degrees(np.arccos(np.clip((a * b).sum(-1), -1, 1)))


def test_normals_on_flat_faces_match_the_analytic_ones():
    errors = []
    for deg in range(0, 90, 9):
        poly = place(RECT, 0.013, 0.007, np.deg2rad(deg))
        s = mask_state(polygon_mask(CAM, poly), CAM)
        edges = np.roll(poly, -1, axis=0) - poly
        face_n = np.stack([edges[:, 1], -edges[:, 0]], 1) / np.linalg.norm(edges, axis=1, keepdims=True)
        for p, n in zip(s.contour, s.normals):
            if np.linalg.norm(poly - p, axis=1).min() < 0.015:
                continue                                          # near a corner
            face = np.argmin([seg_dist(p[None], poly[[i, (i + 1) % 4]])[0] for i in range(4)])
            errors.append(angle_deg(n, face_n[face]))
    assert len(errors) > 100
    assert np.median(errors) < 2.5 and np.max(errors) < 7.0


def test_normals_of_a_disk_are_radial():
    c = np.array([-0.05, 0.04])
    s = mask_state(disk_mask(CAM, c, 0.04), CAM)
    err = angle_deg((s.contour - c) / np.linalg.norm(s.contour - c, axis=1, keepdims=True), s.normals)
    assert np.median(err) < 2.5 and np.percentile(err, 95) < 6.0
    assert np.linalg.norm(s.vcom - c) < 0.5 * PIX
    assert s.area == pytest.approx(np.pi * 0.04 ** 2, rel=0.02)


def test_invalid_masks_name_their_reason():
    empty = mask_state(np.zeros((256, 256), np.uint8), CAM)
    assert not empty.valid and 'empty' in empty.reason and np.isnan(empty.vcom).all()
    two = polygon_mask(CAM, place(SQUARE, -0.1, 0, 0)) | polygon_mask(CAM, place(SQUARE, 0.1, 0, 0))
    s = mask_state(two, CAM)
    assert not s.valid and s.blob_count == 2 and '2 blobs' in s.reason
    assert not mask_state(np.zeros((4, 4, 3), np.uint8), CAM).valid
    speck = polygon_mask(CAM, place(SQUARE, 0, 0, 0))
    speck[5:7, 5:7] = 255                                         # 4 px of noise is ignored
    assert mask_state(speck, CAM).valid


def rect_state():
    return mask_state(polygon_mask(CAM, place(RECT, 0, 0, 0)), CAM)


def test_contact_with_a_flat_face():
    s = rect_state()
    c = first_contacts(s.contour, s.normals, [[-0.1, 0.005], [0.005, 0.1]], [[0.1, 0.005], [0.005, -0.1]])
    assert c.touch.all() and not c.start_overlaps.any()
    tol = 0.0015 + 0.5 * PIX
    np.testing.assert_allclose(c.point, [[-0.04, 0.005], [0.005, 0.02]], atol=tol)
    np.testing.assert_allclose(c.travel, [0.1 - 0.04 - 0.005, 0.1 - 0.02 - 0.005], atol=tol)
    assert angle_deg(c.normal[0], [-1, 0]) < 4 and angle_deg(c.normal[1], [0, 1]) < 4


def test_contact_with_a_corner():
    diamond = place(SQUARE, 0, 0, np.pi / 4)                      # a vertex at (-0.0424, 0)
    s = mask_state(polygon_mask(CAM, diamond), CAM)
    c = first_contacts(s.contour, s.normals, [[-0.15, 0.0]], [[0.0, 0.0]])
    assert c.touch[0]
    np.testing.assert_allclose(c.point[0], [-0.03 * np.sqrt(2), 0], atol=0.0015 + 0.5 * PIX)
    assert c.normal[0, 0] < -0.9                                  # smoothed normal at the tip points back


def test_misses_short_pushes_and_overlapping_starts():
    s = rect_state()
    c = first_contacts(s.contour, s.normals,
                       [[-0.1, 0.05], [-0.1, 0.0], [0.0, 0.0], [-0.042, 0.0]],
                       [[0.1, 0.05], [-0.06, 0.0], [0.1, 0.0], [-0.1, 0.0]])
    assert c.touch.tolist() == [False, False, True, True]          # passes above; stops short
    assert np.isnan(c.point[:2]).all() and np.isinf(c.travel[:2]).all()
    assert c.start_overlaps.tolist() == [False, False, True, True]
    assert c.travel[2] == 0 and c.travel[3] == 0
    np.testing.assert_allclose(c.point[3], [-0.04, 0.0], atol=PIX)


def test_random_contacts_leave_the_disc_just_touching():
    s = mask_state(polygon_mask(CAM, place(L_SHAPE, -0.03, -0.03, 0.7)), CAM)
    rng = np.random.default_rng(1)
    ang = rng.uniform(-np.pi, np.pi, 500)
    starts = s.vcom + 0.15 * np.stack([np.cos(ang), np.sin(ang)], 1)
    aims = s.vcom + rng.uniform(-0.02, 0.02, (500, 2))
    ends = starts + 2 * (aims - starts)
    c = first_contacts(s.contour, s.normals, starts, ends)
    assert c.touch.mean() > 0.9 and not c.start_overlaps.any()
    d = (ends - starts) / np.linalg.norm(ends - starts, axis=1, keepdims=True)
    t = c.touch
    at = starts[t] + c.travel[t, None] * d[t]
    np.testing.assert_allclose(seg_dist(at, s.contour), 0.005, atol=1e-9)
    before = starts[t] + (c.travel[t, None] - 0.001) * d[t]
    assert (seg_dist(before, s.contour) > 0.005).all()
    np.testing.assert_allclose(np.linalg.norm(at - c.point[t], axis=1), 0.005, atol=1e-9)


def test_push_end_is_25mm_beyond_contact():
    s = rect_state()
    e = push_end([-0.1, 0.005], [1.0, 0.0], s.contour, s.normals)
    np.testing.assert_allclose(e, [-0.045 + 0.025, 0.005], atol=0.0015 + 0.5 * PIX)
    many = push_end([[-0.1, 0.005], [-0.1, 0.1]], [[2.0, 0.0], [1.0, 0.0]], s.contour, s.normals)
    np.testing.assert_allclose(many[0], e, atol=1e-12)
    assert np.isnan(many[1]).all()


def test_table_crop_orientation_and_area():
    poly = place([[0, 0], [0.03, 0], [0.03, 0.015], [0, 0.015]], 0.05, 0.05, 0)  # x 5..8 cm, y 5..6.5 cm
    crop = table_crop(polygon_mask(CAM, poly), CAM, (0.05, 0.05))
    rows, cols = np.nonzero(crop)
    assert crop.shape == (64, 64) and set(np.unique(crop)) <= {0, 255}
    assert rows.max() <= 32 and rows.min() >= 26                   # +y is up (row 0)
    assert cols.min() >= 31 and cols.max() <= 42                   # +x is right
    assert len(rows) * 0.003 ** 2 == pytest.approx(0.03 * 0.015, rel=0.15)


@pytest.mark.parametrize('shape', [L_SHAPE, TRIANGLE])
@pytest.mark.parametrize('move', [(0.03, -0.02, 37.0), (-0.06, 0.05, -150.0), (0.0, 0.0, 179.0)])
def test_relative_pose_of_a_moved_mask(shape, move):
    dx, dy, deg = move
    poly_a = place(shape, -0.02, 0.01, 0.4)
    c = centroid(poly_a)
    yaw = np.deg2rad(deg)
    rot = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    poly_b = (poly_a - c) @ rot.T + c + [dx, dy]
    r = relative_pose(polygon_mask(CAM, poly_a), polygon_mask(CAM, poly_b), CAM)
    assert np.hypot(r.dx - dx, r.dy - dy) < PIX
    assert abs(np.degrees(np.angle(np.exp(1j * (r.dyaw - yaw))))) < 2.0
    assert not r.ambiguous and r.overlap > 0.9 and r.second_overlap < r.overlap - 0.1


def test_relative_pose_flags_symmetric_shapes():
    sq_a = polygon_mask(CAM, place(SQUARE, 0, 0, 0.2))
    sq_b = polygon_mask(CAM, place(SQUARE, 0.02, 0.01, 0.5))
    r = relative_pose(sq_a, sq_b, CAM)
    assert r.ambiguous
    assert min(abs(np.degrees(r.dyaw - 0.3 - k * np.pi / 2)) for k in range(-3, 3)) < 2.0
    d = relative_pose(disk_mask(CAM, (0, 0), 0.04), disk_mask(CAM, (0.03, 0), 0.04), CAM)
    assert d.ambiguous and abs(d.dx - 0.03) < PIX


def test_relative_pose_rejects_bad_masks():
    with pytest.raises(ValueError, match='mask b: empty'):
        relative_pose(polygon_mask(CAM, place(SQUARE, 0, 0, 0)), np.zeros((256, 256), np.uint8), CAM)


def test_transform_mask_matches_the_moved_shape():
    poly = place(L_SHAPE, -0.05, 0.0, 0.3)
    c = centroid(poly)
    yaw = np.deg2rad(50)
    rot = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    want = polygon_mask(CAM, (poly - c) @ rot.T + c + [0.04, -0.03])
    got = transform_mask(polygon_mask(CAM, poly), CAM, 0.04, -0.03, yaw)
    assert got.shape == want.shape and got.dtype == np.uint8
    iou = np.count_nonzero((got > 0) & (want > 0)) / np.count_nonzero((got > 0) | (want > 0))
    assert iou > 0.93
    s = mask_state(got, CAM)
    assert np.linalg.norm(s.vcom - (c + [0.04, -0.03])) < PIX


def test_fde_features_layout():
    f = fde_features(end=[[1.0, 2.0]], contact=[[3.0, 4.0]], normal=[[0.0, 1.0]],
                     vcom=[0.5, 0.25], pcom=[0.75, 0.5], area=0.01)
    assert f.dtype == np.float32 and f.shape == (1, 11)
    np.testing.assert_allclose(f[0], [0.5, 1.75, 2.5, 3.75, 0, 1, 0.5, 0.25, 0.25, 0.25, 0.01], rtol=1e-6)
    assert fde_features(np.zeros((7, 2)), np.zeros((7, 2)), np.zeros((7, 2)), [0, 0], [0, 0], 1.0).shape == (7, 11)


def test_clear_starts_backs_off_along_the_push_line():
    square = np.array([[-0.02, -0.02], [0.02, -0.02], [0.02, 0.02], [-0.02, 0.02]])
    contour = np.concatenate([np.linspace(a, b, 20, endpoint=False)
                              for a, b in zip(square, np.roll(square, -1, axis=0))])
    starts = np.array([[-0.025, 0.0], [-0.06, 0.0], [-0.03, 0.021]])
    dirs = np.array([[1.0, 0.0], [1.0, 0.0], [1.0, 0.0]])
    out = clear_starts(contour, starts, dirs, clearance=0.012, step=0.001)
    gaps = np.sqrt(((out[:, None] - contour[None]) ** 2).sum(-1)).min(1)
    assert np.all(gaps >= 0.012)
    np.testing.assert_allclose(out[1], starts[1])                  # already clear: unchanged
    np.testing.assert_allclose(out[:, 1], starts[:, 1])            # moved along the line only
    assert out[0, 0] == pytest.approx(-0.032, abs=1e-9) and out[2, 0] < starts[2, 0]
    stuck = clear_starts(contour, starts[:1], dirs[:1], clearance=0.012, step=0.001, max_back=0.002)
    assert np.all(np.isnan(stuck))
