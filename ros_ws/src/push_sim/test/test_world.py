"""PushWorld in fast mode: object construction, pose frames, push physics, rejections, camera."""
import numpy as np
import pybullet as pb
import pytest

from push_sim import objects
from push_sim.world import PushWorld

BOX = objects.spec_from_dict({'name': 'box', 'shape': 'polygon', 'height': 0.04, 'mass': 0.4,
                              'friction': 0.5, 'pcom': [0.0, 0.0],
                              'vertices': [[-0.06, -0.025], [0.06, -0.025], [0.06, 0.025],
                                           [-0.06, 0.025]]})


def _lib(name):
    return {s.name: s for s in objects.load_objects(objects.library_path('train'))}[name]


@pytest.fixture(scope='module')
def world():
    w = PushWorld('fast')
    yield w
    w.close()


def test_body_has_the_spec_mass_and_pcom(world):
    spec = _lib('l_block')
    world.reset(spec, (0.05, -0.02, 0.4), pcom_offset=(0.01, -0.005))
    mass = pb.getDynamicsInfo(world.body, -1, physicsClientId=world.client)[0]
    assert mass == pytest.approx(0.3)
    com = pb.getBasePositionAndOrientation(world.body, physicsClientId=world.client)[0]
    np.testing.assert_allclose(com[:2], world.true_pcom(), atol=1e-6)
    assert com[2] == pytest.approx(spec.height / 2, abs=2e-3)


def test_pose_is_the_polygon_frame_with_a_large_pcom_offset(world):
    spec = _lib('l_block')
    pose = (0.1, -0.05, 0.7)
    offset = (0.025, -0.012)               # ~3 cm from the centroid, toward the L's long arm
    world.reset(spec, pose, pcom_offset=offset)
    np.testing.assert_allclose(world.object_pose(), pose, atol=5e-4)
    c, s = np.cos(pose[2]), np.sin(pose[2])
    rot = np.array([[c, -s], [s, c]])
    np.testing.assert_allclose(world.centroid(), pose[:2] + rot @ spec.centroid(), atol=5e-4)
    yaw = world.object_pose()[2]
    rot = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    np.testing.assert_allclose(world.true_pcom(), world.centroid() + rot @ np.array(offset),
                               atol=1e-9)
    np.testing.assert_allclose(world.footprint()[0], pose[:2], atol=5e-4)  # vertex (0, 0)


def test_push_through_the_pcom_translates(world):
    world.reset(BOX, (0.0, 0.0, 0.0), pcom_offset=(0.0, 0.0))
    out = world.push((-0.08, 0.0), (-0.03, 0.0))
    assert out.ok and out.contact_made
    d = out.pose_after - out.pose_before
    assert 0.034 < d[0] < 0.038                 # 3.5 cm of pusher travel after contact
    assert abs(d[1]) < 0.002 and abs(np.degrees(d[2])) < 3.0


def test_push_along_the_short_axis_through_an_offset_pcom_translates(world):
    world.reset(BOX, (0.0, 0.0, 0.0), pcom_offset=(0.03, 0.0))
    out = world.push((0.03, -0.05), (0.03, 0.01))
    d = out.pose_after - out.pose_before
    assert d[1] > 0.02 and abs(np.degrees(d[2])) < 3.0


@pytest.mark.parametrize('x, direction, sign', [(0.03, 1, 1), (-0.03, 1, -1),
                                                (0.03, -1, -1), (-0.03, -1, 1)])
def test_offset_push_turns_the_way_physics_says(world, x, direction, sign):
    """Pushing on the +x side while moving +y turns the object counter-clockwise (+yaw)."""
    world.reset(BOX, (0.0, 0.0, 0.0), pcom_offset=(0.0, 0.0))
    y0 = -0.045 * direction
    out = world.push((x, y0), (x, y0 + 0.045 * direction))
    dyaw = out.pose_after[2] - out.pose_before[2]
    assert np.sign(dyaw) == sign and abs(np.degrees(dyaw)) > 5


def test_a_miss_is_executed_without_contact(world):
    world.reset(BOX, (0.0, 0.0, 0.0))
    out = world.push((-0.2, 0.2), (0.2, 0.2))
    assert out.ok and not out.contact_made
    np.testing.assert_allclose(out.pose_after, out.pose_before, atol=1e-3)


def test_no_contact_outlives_the_push_that_made_it(world):
    """A push that ends pressed on the object leaves no contact points behind once the pusher is
    parked: Bullet keeps a pair's points until a collision pass sees the pair apart, and the next
    push's first step would solve them from its new start, centimetres deep (a kick that tipped
    objects over)."""
    world.reset(BOX, (0.0, 0.0, 0.0), pcom_offset=(0.0, 0.0))
    assert world.push((-0.12, 0.0), (-0.05, 0.0), speed=0.01).contact_made
    assert pb.getContactPoints(world._pusher, world.body, physicsClientId=world.client) == ()
    start = (float(world.footprint()[:, 0].max()) + 0.012, 0.0)
    out = world.push(start, (start[0] + 0.05, 0.0))              # away from it: nothing moves
    assert out.ok and not out.contact_made
    np.testing.assert_allclose(out.pose_after, out.pose_before, atol=1e-3)


@pytest.mark.parametrize('start, end, reason', [
    ((np.nan, 0.0), (0.1, 0.0), 'NaN'),
    ((-0.1, 0.0), (-0.1, 0.0), 'zero length'),
    ((-0.1, 0.0), (0.5, 0.0), 'outside the workspace'),
    ((0.0, 0.0), (0.1, 0.0), 'inside the object'),
    ((-0.064, 0.0), (0.1, 0.0), 'inside the object'),   # closer than the pusher radius
])
def test_rejections_change_nothing(world, start, end, reason):
    world.reset(BOX, (0.0, 0.0, 0.0))
    before = world.object_pose()
    out = world.push(start, end)
    assert not out.ok and not out.executed and reason in out.reason
    np.testing.assert_array_equal(world.object_pose(), before)


def test_speed_is_checked(world):
    world.reset(BOX, (0.0, 0.0, 0.0))
    assert 'speed' in world.push((-0.1, 0.0), (-0.05, 0.0), speed=5.0).reason
    slow = world.push((-0.1, 0.0), (-0.05, 0.0), speed=1e-300)     # would step for ~1e300 s
    assert not slow.executed and 'speed 1e-300 m/s outside [0.005, 0.2] m/s' in slow.reason


def test_save_and_restore_state(world):
    world.reset(BOX, (0.0, 0.0, 0.0), pcom_offset=(0.02, 0.0))
    state = world.save_state()
    first = world.push((-0.08, 0.01), (-0.03, 0.01)).pose_after
    world.restore_state(state)
    np.testing.assert_allclose(world.object_pose(), (0.0, 0.0, 0.0), atol=5e-4)
    again = world.push((-0.08, 0.01), (-0.03, 0.01)).pose_after
    np.testing.assert_allclose(again, first, atol=1e-6)       # deterministic replay
    world.discard_state(state)
    world.reset(BOX, (0.0, 0.0, 0.0))
    with pytest.raises(ValueError):
        world.restore_state(state)


@pytest.mark.parametrize('pose', [(0.0, 0.0, 0.0), (0.2, 0.15, 1.0), (-0.22, 0.1, -0.5),
                                  (0.1, -0.23, 2.5)])
def test_mask_centroid_matches_the_projected_centroid(world, pose):
    """A thin L (5 mm: its side walls add nothing to the view) across the workspace."""
    spec = objects.spec_from_dict({**_lib('l_block').to_dict(), 'height': 0.005})
    world.reset(spec, pose)
    mask = world.render_mask()
    assert mask.shape == (256, 256) and mask.dtype == np.uint8
    assert set(np.unique(mask)) == {0, 255}
    v, u = np.nonzero(mask)
    top = world.camera.project(np.array([[*world.centroid(), spec.height]]))[0]
    assert np.hypot(u.mean() - top[0], v.mean() - top[1]) < 1.0
    scale = 500.0 / (1.5 - spec.height)             # px per m on the top face
    assert len(u) == pytest.approx((0.08 * 0.03 + 0.03 * 0.04) * scale ** 2, rel=0.1)


def test_tall_object_mask_shows_its_walls_off_centre(world):
    """Perspective: off the optical axis the camera also sees the walls, toward the centre."""
    spec = _lib('box_square')
    world.reset(spec, (0.22, 0.0, 0.0))
    v, u = np.nonzero(world.render_mask())
    top = world.camera.project(np.array([[0.22, 0.0, spec.height]]))[0]
    assert -3.0 < u.mean() - top[0] < 0.0 and abs(v.mean() - top[1]) < 1.0


def test_camera_info_is_the_architecture_camera(world):
    info = world.camera_info()
    np.testing.assert_allclose(info['K'], [[500, 0, 127.5], [0, 500, 127.5], [0, 0, 1]])
    assert (info['width'], info['height']) == (256, 256)
    assert info['position'] == (0.0, 0.0, 1.5) and info['quaternion'] == (1.0, 0.0, 0.0, 0.0)
    # table +x is image +u, table +y is image -v; 3 mm per pixel at the table
    uv = world.camera.project(np.array([[0.0, 0.0, 0.0], [0.03, 0.0, 0.0], [0.0, 0.03, 0.0]]))
    np.testing.assert_allclose(uv, [[127.5, 127.5], [137.5, 127.5], [127.5, 117.5]])


def test_a_tipped_object_is_refused_with_the_reason(world):
    """An object lying on its side is not pushed: the driver says it has tipped over."""
    spec = objects.ObjectSpec('box', 'polygon', 0.04, 0.3, 0.5, ((-0.04, -0.02), (0.04, -0.02), (0.04, 0.02), (-0.04, 0.02)))
    world.reset(spec, (0.0, 0.0, 0.0))
    assert world.tilt() < 0.01 and world.check_push((-0.1, 0.0), (0.0, 0.0)) == ''
    pb.resetBasePositionAndOrientation(world.body, (0.0, 0.0, 0.03), pb.getQuaternionFromEuler((1.5708, 0, 0)),
                                       physicsClientId=world.client)
    reason = world.check_push((-0.1, 0.0), (0.0, 0.0))
    assert 'has tipped over (90 deg from upright)' in reason


def test_an_episode_does_not_depend_on_the_episodes_before_it(world):
    """Every reset builds a fresh world: the same episode gives the same floats after other
    episodes in this world as in a new one (the evaluator's workers run trials in any order)."""
    spec = _lib('l_block')

    def episode(w):
        w.reset(spec, (0.03, -0.02, 0.5), pcom_offset=(0.01, 0.004))
        c = w.centroid()
        poses = [w.object_pose(), w.push(c - (0.12, 0.01), c - (0.02, 0.0)).pose_after]
        c = w.centroid()
        poses.append(w.push(c - (0.0, 0.12), c - (0.01, 0.03)).pose_after)
        return np.array(poses), w.render_mask()

    world.reset(BOX, (0.1, 0.1, 1.0), pcom_offset=(0.02, 0.0))
    world.push((0.0, 0.1), (0.08, 0.1))
    after_others = episode(world)
    fresh = PushWorld('fast')
    try:
        alone = episode(fresh)
    finally:
        fresh.close()
    assert np.array_equal(after_others[0], alone[0]) and np.array_equal(after_others[1], alone[1])
    assert np.abs(alone[0][-1] - alone[0][0]).max() > 0.005          # the pushes moved it
