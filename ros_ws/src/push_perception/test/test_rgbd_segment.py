"""rgbd_segment on synthetic RGB-D frames (bench_rgbd's renderer): the mask against the exact one,
the height, the arm, several objects, distortion, the still-scene check and every refusal."""
import json
import re

import cv2
import numpy as np
import pytest

from push_perception import bench_rgbd as syn
from push_perception.rgbd_segment import RgbdSegmenter, SegmentConfig, depth_to_metres, fill_holes

TILTED = syn.tilted_pose(6.0, 40.0, 0.70)


def segmenter(pose=TILTED, plane=None, **config) -> RgbdSegmenter:
    seg = RgbdSegmenter(SegmentConfig(**config))
    seg.set_camera(syn.K, syn.WIDTH, syn.HEIGHT)
    seg.set_pose(pose, plane)
    return seg


def depth_frames(frame, seed: int, n: int = 2, **kw):
    rng = np.random.default_rng(seed)
    return [depth_to_metres(syn.sensor_depth(frame.depth, rng, **kw), '16UC1') for _ in range(n)]


def still(seg, frame, seed: int = 1, **kw):
    """The result of the second of two frames of the same (still) scene."""
    for depth in depth_frames(frame, seed, **kw):
        result = seg.segment(frame.color, depth)
    return result


@pytest.fixture(scope='module')
def scenes():
    rng = np.random.default_rng(3)
    objects = {
        'box': syn.box(0.06, -0.04, 0.5, 0.10, 0.05, 0.04, rgb=(200, 60, 40)),
        'cylinder': syn.cylinder(-0.12, 0.07, 0.04, 0.03, rgb=(40, 90, 180)),
        'l_shape': syn.polygon(syn.L_SHAPE, 0.15, 0.09, -0.8, 0.05, rgb=(60, 150, 70)),
    }
    return {name: (prism, syn.render(TILTED, [prism], rng)) for name, prism in objects.items()}


@pytest.mark.parametrize('name', ['box', 'cylinder', 'l_shape'])
def test_masks_match_the_exact_ones_with_noise_holes_and_edge_dropouts(scenes, name):
    prism, frame = scenes[name]
    result = still(segmenter(), frame, shift=(1, -1))
    assert result.reason == '' and result.warnings == [] and result.n_blobs == 1
    assert result.mask.dtype == np.uint8 and set(np.unique(result.mask)) == {0, 255}
    assert syn.iou(result.mask, frame.mask()) >= 0.95
    assert abs(result.height - prism.z1) < 0.004


def test_the_colour_refinement_beats_the_depth_outline(scenes):
    _, frame = scenes['box']
    refined = still(segmenter(), frame, shift=(1, 1))
    depth_only = still(segmenter(band_px=0, unknown_px=0), frame, shift=(1, 1))
    exact = frame.mask()
    assert syn.iou(refined.mask, exact) > syn.iou(depth_only.mask, exact) + 0.05


def test_the_bench_on_random_scenes(tmp_path):
    """Random objects, cameras 0.62-1.30 m high, tilted 0-8 deg (the bench's default: 40 scenes)."""
    out = tmp_path / 'bench.json'
    syn.main(['--out', str(out), '--frames', '6', '--seed', '5'])
    results = json.loads(out.read_text())
    assert results['frames'] == 6 and results['refused'] == []
    assert results['iou']['median'] >= 0.97 and results['iou']['min'] >= 0.9
    assert results['height_error_mm']['max'] < 4.0
    assert results['ms_per_frame']['median'] > 0 and results['cpu_ms_per_frame']['median'] > 0


def test_holes_inside_the_object_are_filled(scenes):
    _, frame = scenes['box']
    seg = segmenter()
    ys, xs = np.nonzero(frame.mask())
    for depth in depth_frames(frame, 5):
        cv2.circle(depth, (int(xs.mean()), int(ys.mean())), 6, np.nan, -1)
        result = seg.segment(frame.color, depth)
    assert result.mask is not None and syn.iou(result.mask, frame.mask()) >= 0.95


def test_heights_from_the_table_plane_agree_with_those_from_the_pose(scenes):
    prism, frame = scenes['cylinder']
    R, t = TILTED[:3, :3], TILTED[:3, 3]
    plane = (-R[2], -t[2])                     # sign flipped: set_pose turns it to face the camera
    result = still(segmenter(plane=plane), frame)
    assert syn.iou(result.mask, frame.mask()) >= 0.95 and abs(result.height - prism.z1) < 0.004


def test_a_32fc1_depth_gives_the_same_mask(scenes):
    _, frame = scenes['l_shape']
    rng = np.random.default_rng(2)
    seg = segmenter()
    for _ in range(2):
        metres = syn.sensor_depth(frame.depth, rng).astype(np.float32) / 1000.0
        metres[metres == 0] = np.nan
        result = seg.segment(frame.color, depth_to_metres(metres, '32FC1'))
    assert syn.iou(result.mask, frame.mask()) >= 0.95


def test_deep_noise_far_away_and_a_steeper_camera():
    rng = np.random.default_rng(11)
    pose = syn.tilted_pose(8.0, -120.0, 0.74)
    prism = syn.box(-0.1, -0.08, 1.1, 0.08, 0.06, 0.03, rgb=(230, 200, 40))
    frame = syn.render(pose, [prism], rng)
    result = still(segmenter(pose), frame, noise=0.004)       # sigma 2.2 mm at 0.74 m
    assert syn.iou(result.mask, frame.mask()) >= 0.95 and abs(result.height - prism.z1) < 0.005


def test_an_object_of_the_table_colour_falls_back_to_the_depth():
    rng = np.random.default_rng(4)
    prism = syn.box(0.0, 0.0, 0.3, 0.09, 0.06, 0.04, rgb=tuple(syn.TABLE_RGB))
    frame = syn.render(TILTED, [prism], rng, shadow=0.0)
    result = still(segmenter(), frame)
    assert result.mask is not None and syn.iou(result.mask, frame.mask()) >= 0.85


def test_a_distorted_camera_is_undistorted_onto_its_pinhole_model():
    frame = syn.render(TILTED, [syn.box(0.2, 0.14, 0.4, 0.08, 0.05, 0.04, rgb=(200, 60, 40))],
                       np.random.default_rng(14))
    D = np.array([-0.25, 0.08, 0.001, -0.001, 0.0])
    v, u = np.mgrid[0:syn.HEIGHT, 0:syn.WIDTH].astype(np.float32)
    ideal = cv2.undistortPoints(np.stack([u.ravel(), v.ravel()], axis=1)[:, None], syn.K, D, P=syn.K)
    map_x, map_y = (ideal[:, 0, i].reshape(u.shape).astype(np.float32) for i in (0, 1))
    colour = cv2.remap(frame.color, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    seg = RgbdSegmenter()
    seg.set_camera(syn.K, syn.WIDTH, syn.HEIGHT, D, 'plumb_bob')
    seg.set_pose(TILTED)
    for depth in depth_frames(frame, 6):
        distorted = cv2.remap(depth, map_x, map_y, cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT,
                              borderValue=float('nan'))
        result = seg.segment(colour, distorted)
    assert syn.iou(result.mask, frame.mask()) >= 0.93
    distorted_mask = cv2.remap(frame.mask(), map_x, map_y, cv2.INTER_NEAREST)
    assert syn.iou(distorted_mask, frame.mask()) < 0.9                   # the distortion matters
    with pytest.raises(ValueError, match="'equidistant'"):
        seg.set_camera(syn.K, syn.WIDTH, syn.HEIGHT, [0.1, 0.0, 0.0, 0.0], 'equidistant')


@pytest.fixture(scope='module')
def two_objects():
    rng = np.random.default_rng(8)
    small = syn.cylinder(-0.1, 0.0, 0.035, 0.03, rgb=(40, 90, 180))
    large = syn.box(0.12, 0.05, 0.2, 0.12, 0.07, 0.04, rgb=(200, 60, 40))
    return (syn.render(TILTED, [small], rng), syn.render(TILTED, [small, large], rng))


def test_two_objects_keep_the_largest_without_a_last_mask(two_objects):
    _, both = two_objects
    result = still(segmenter(), both)
    assert result.n_blobs == 2 and 'kept the largest' in result.warnings[0]
    assert syn.iou(result.mask, both.mask(1)) >= 0.95


def test_two_objects_keep_the_one_nearest_the_last_mask(two_objects):
    alone, both = two_objects
    seg = segmenter()
    assert still(seg, alone).mask is not None
    result = seg.segment(both.color, depth_frames(both, 9, 1)[0])
    assert result.n_blobs == 2 and len(result.warnings) == 1
    assert "2 blobs above the table: kept the one nearest the last mask's centroid" in result.warnings[0]
    assert syn.iou(result.mask, both.mask(0)) >= 0.95


@pytest.fixture(scope='module')
def arm_scenes():
    """An object and an arm: a bar above max_height coming in from beyond the image border and a
    pusher, a thin column from 5 mm above the table up past max_height (the wrist); the arm alone."""
    rng = np.random.default_rng(12)
    obj = syn.box(-0.1, 0.05, 0.3, 0.08, 0.05, 0.04, rgb=(200, 60, 40))
    bar = syn.Prism(np.array([[-0.8, -0.15], [0.0, -0.15], [0.0, -0.10], [-0.8, -0.10]]), 0.40,
                    (120, 120, 130), 0.32)
    pusher = syn.Prism(syn.cylinder(0.1, 0.1, 0.005, 0.36, sides=16).footprint, 0.36,
                       (150, 150, 150), 0.005)
    return syn.render(TILTED, [obj, bar, pusher], rng), syn.render(TILTED, [bar, pusher], rng)


def test_the_arm_is_never_the_object_and_stops_masks(arm_scenes):
    scene, _ = arm_scenes
    assert np.count_nonzero(scene.labels == 1) > 1000      # the arm is in view
    assert np.count_nonzero(scene.labels == 2) > 1000
    result = still(segmenter(arm_clear_px=10 ** 6), scene)
    assert result.n_blobs == 1 and result.warnings == []
    assert syn.iou(result.mask, scene.mask(0)) >= 0.95
    refused = still(segmenter(), scene)
    assert refused.mask is None and refused.reason.startswith('arm in view:')
    assert 'above max_height 0.30 m in the workspace' in refused.reason


def test_the_pusher_alone_is_no_object(arm_scenes):
    _, arm = arm_scenes
    result = still(segmenter(arm_clear_px=10 ** 6), arm)
    assert result.mask is None and result.reason.startswith('no object on the table')
    assert 'dropped: touching the arm, the workspace edge or the image border' in result.reason


def test_an_object_cut_by_the_image_border_is_dropped():
    frame = syn.render(TILTED, [syn.box(0.05, -0.27, 0.0, 0.1, 0.08, 0.04, rgb=(200, 60, 40))],
                       np.random.default_rng(13))
    ys, xs = np.nonzero(frame.mask())
    assert ys.min() == 0 or ys.max() == syn.HEIGHT - 1 or xs.min() == 0 or xs.max() == syn.WIDTH - 1
    result = still(segmenter(), frame)
    assert result.mask is None and 'no object on the table' in result.reason and '1 dropped' in result.reason


def test_a_mask_only_once_two_frames_agree(scenes):
    prism, frame = scenes['box']
    seg = segmenter()
    first, second = depth_frames(frame, 3)
    assert seg.segment(frame.color, first).reason == \
        'waiting for a second frame to check that the scene is still'
    assert seg.segment(frame.color, second).mask is not None
    moved = syn.render(TILTED, [syn.Prism(prism.footprint + [0.008, 0.0], prism.z1, prism.rgb)],
                       np.random.default_rng(1))
    result = seg.segment(moved.color, depth_frames(moved, 4, 1)[0])
    assert result.mask is None and result.reason.startswith('scene not still:')
    assert re.search(r'changed height by more than \d+ mm since the last frame', result.reason)
    again = seg.segment(moved.color, depth_frames(moved, 5, 1)[0])
    assert again.mask is not None and syn.iou(again.mask, moved.mask()) >= 0.95


def test_every_bad_input_has_its_reason(scenes):
    _, frame = scenes['box']
    depth = depth_frames(frame, 1, 1)[0]
    bare = RgbdSegmenter()
    assert bare.segment(frame.color, depth).reason == 'no camera intrinsics and camera pose yet'
    bare.set_camera(syn.K, syn.WIDTH, syn.HEIGHT)
    assert bare.segment(frame.color, depth).reason == 'no camera pose yet'
    seg = segmenter()
    assert 'colour image must be (h, w, 3) uint8' in seg.segment(frame.color[..., 0], depth).reason
    assert 'colour image must be' in seg.segment(frame.color.astype(np.float32), depth).reason
    as_mm = np.zeros(depth.shape, np.uint16)
    assert 'depth image must be (h, w) float metres' in seg.segment(frame.color, as_mm).reason
    assert seg.segment(frame.color, depth[:240, :320]).reason == \
        'image sizes disagree: colour 640x480, depth 320x240, camera info 640x480'
    assert seg.segment(frame.color, np.full(depth.shape, np.nan, np.float32)).reason == \
        'depth image has no readings (all zero or NaN)'
    assert seg.segment(frame.color, depth_to_metres(as_mm, '16UC1')).reason == \
        'depth image has no readings (all zero or NaN)'
    table = syn.render(TILTED, [], np.random.default_rng(0))
    empty = still(seg, table)
    assert empty.mask is None and empty.reason == ('no object on the table: no blob of at least 2.0 cm^2 '
                                                   'between 5 mm and 0.30 m in the workspace')


def test_depth_conversion_follows_rep_118():
    mm = np.array([[0, 1000], [655, 65535]], np.uint16)
    m = depth_to_metres(mm, '16UC1')
    assert m.dtype == np.float32 and np.isnan(m[0, 0])
    assert m[0, 1] == pytest.approx(1.0) and m[1, 0] == pytest.approx(0.655)
    f = depth_to_metres(np.array([[np.nan, 0.0], [np.inf, 0.7]], np.float32), '32FC1')
    assert np.isnan(f[:, 0]).all() and np.isnan(f[0, 1]) and f[1, 1] == pytest.approx(0.7)
    with pytest.raises(ValueError, match="got 'rgb8'"):
        depth_to_metres(mm, 'rgb8')
    with pytest.raises(ValueError, match='16UC1 depth must be uint16'):
        depth_to_metres(mm.astype(np.float32), '16UC1')


def test_cameras_and_configs_that_cannot_work_are_refused():
    seg = RgbdSegmenter()
    with pytest.raises(ValueError, match='not a pinhole'):
        seg.set_camera(np.zeros((3, 3)), 640, 480)
    with pytest.raises(ValueError, match='size must be positive'):
        seg.set_camera(syn.K, 0, 480)
    up = syn.look_at((0.0, 0.0, 0.7), (0.0, 0.0, 2.0))
    with pytest.raises(ValueError, match='does not look down'):
        seg.set_pose(up)
    scaled = TILTED.copy()
    scaled[:3, :3] *= 2.0
    with pytest.raises(ValueError, match='not a rotation'):
        seg.set_pose(scaled)
    with pytest.raises(ValueError, match='min_height < max_height'):
        RgbdSegmenter(SegmentConfig(min_height=0.4))
    with pytest.raises(ValueError, match='band_px must be >= 0'):
        RgbdSegmenter(SegmentConfig(band_px=-1))


def test_fill_holes_fills_only_enclosed_regions():
    mask = np.zeros((9, 9), np.uint8)
    mask[1:8, 1:8] = 1
    mask[3:6, 3:6] = 0
    mask[0:3, 6] = 0                      # a notch open to the border stays open
    filled = fill_holes(mask)
    assert filled[4, 4] == 1 and filled[1, 6] == 0 and filled.sum() == mask.sum() + 9
