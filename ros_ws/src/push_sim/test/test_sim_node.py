"""The sim node over DDS (arm mode): reset, a push that moves the object, rejections."""
import math

import numpy as np
import pytest

from geometry_msgs.msg import PoseStamped

import driver_conformance as dc
from push_msgs.msg import PushResult
from push_msgs.srv import GetGroundTruth, ResetEpisode
from ros_helpers import sim_command, sim_env

DOMAIN_ID = 163
pytestmark = [pytest.mark.ros, pytest.mark.timeout(180)]


@pytest.fixture(scope='module')
def sim():
    def record_truth(probe):
        probe.truth = []
        probe.create_subscription(PoseStamped, '/sim/object_pose', probe.truth.append, 10)

    with dc.probed_driver(sim_command('mode:=arm', 'seed:=3'), DOMAIN_ID, env=sim_env(),
                          setup=record_truth) as probe_and_proc:
        yield probe_and_proc


def _call(probe, srv_type, name, request, timeout=20.0):
    client = probe.create_client(srv_type, name)
    try:
        assert client.wait_for_service(timeout_sec=timeout), f'{name} not available'
        future = client.call_async(request)
        assert probe.spin_until(future.done, timeout), f'{name} did not answer'
        return future.result()
    finally:
        probe.destroy_client(client)


def _reset(probe, **fields):
    return _call(probe, ResetEpisode, '/sim/reset', ResetEpisode.Request(**fields))


def test_reset_push_and_new_mask(sim):
    probe, _ = sim
    r = _reset(probe, object_name='j_hook', x=0.05, y=-0.02, yaw=0.4, use_pcom=True,
               pcom=[0.01, 0.0])
    assert r.success, r.message
    assert r.object_name == 'j_hook'
    assert r.pose.position.x == pytest.approx(0.05, abs=1e-3)
    yaw = 2 * math.atan2(r.pose.orientation.z, r.pose.orientation.w)
    assert yaw == pytest.approx(0.4, abs=0.01)
    n = len(probe.masks)
    assert probe.spin_until(lambda: len(probe.masks) > n, 5.0)
    before = probe.object_xy(probe.masks[-1])
    cmd = probe.send((before[0] - 0.12, before[1]), (before[0] + 0.01, before[1]))
    result = probe.result_for(cmd, 60.0)
    assert result.status == PushResult.EXECUTED, result.reason
    assert result.duration > 0
    assert probe.spin_until(lambda: any(m.header.stamp == result.mask_stamp
                                        for m in probe.masks), 10.0)
    mask = next(m for m in probe.masks if m.header.stamp == result.mask_stamp)
    moved = probe.object_xy(mask) - before
    assert moved[0] > 0.01, moved
    gt = _call(probe, GetGroundTruth, '/sim/ground_truth', GetGroundTruth.Request())
    assert gt.success and gt.object_name == 'j_hook'
    assert gt.pose.position.x - r.pose.position.x == pytest.approx(moved[0], abs=0.005)
    assert np.hypot(gt.centroid.x - (before[0] + moved[0]),
                    gt.centroid.y - (before[1] + moved[1])) < 0.006
    assert probe.spin_until(lambda: probe.truth, 5.0)
    assert probe.truth[-1].header.frame_id == 'table'
    # The state right after a push, asked for by its id, is still that state after a later push.
    after = probe.object_xy(mask)
    second = probe.send((after[0] - 0.12, after[1]), (after[0] + 0.01, after[1]))
    assert probe.result_for(second, 60.0).status == PushResult.EXECUTED
    now = _call(probe, GetGroundTruth, '/sim/ground_truth', GetGroundTruth.Request())
    then = _call(probe, GetGroundTruth, '/sim/ground_truth', GetGroundTruth.Request(after_push=cmd))
    assert then.success and (then.pose, then.centroid, then.pcom) == (gt.pose, gt.centroid, gt.pcom)
    assert now.centroid.x - then.centroid.x > 0.01
    unknown = _call(probe, GetGroundTruth, '/sim/ground_truth', GetGroundTruth.Request(after_push=1))
    assert not unknown.success and 'no executed push with id 1' in unknown.message


def test_malformed_commands_are_rejected_with_reasons(sim):
    probe, proc = sim
    assert _reset(probe, object_name='arrow', x=0.0, y=0.0, yaw=0.0).success
    cases = {'NaN': ((math.nan, 0.0), (0.1, 0.0)),
             'zero length': ((0.2, 0.2), (0.2, 0.2)),
             'outside the workspace': ((0.0, 0.0), (0.0, 0.6)),
             'inside the object': ((0.0, 0.0), (0.1, 0.0))}
    for reason, (s, e) in cases.items():
        r = probe.result_for(probe.send(s, e), 20.0)
        assert r.status == PushResult.REJECTED and reason in r.reason, (reason, r.reason)
    negative = probe.result_for(probe.send((-0.2, 0.0), (-0.15, 0.0), speed=-1.0), 20.0)
    assert negative.status == PushResult.REJECTED and 'speed' in negative.reason
    assert proc.poll() is None
    ok = probe.result_for(probe.send((-0.2, 0.15), (-0.1, 0.15)), 60.0)   # still serving
    assert ok.status == PushResult.EXECUTED, ok.reason


def test_bad_resets_are_refused(sim):
    probe, _ = sim
    assert 'unknown object' in _reset(probe, object_name='no_such').message
    assert 'outside the object workspace' in _reset(probe, x=0.4).message
    bad_yaml = _reset(probe, object_yaml='{name: x, shape: polygon, vertices: [[0, 0]], '
                                         'height: 0.03, mass: 0.2, friction: 0.5}')
    assert not bad_yaml.success and 'vertices' in bad_yaml.message
    disk = _reset(probe, object_yaml='{name: puck, shape: circle, radius: 0.04, height: 0.03, '
                                     'mass: 0.2, friction: 0.4, pcom: [0.01, 0.0]}')
    assert disk.success and disk.object_name == 'puck'
    assert disk.pcom.x == pytest.approx(0.01, abs=1e-3)


def test_joint_states_while_pushing(sim):
    probe, _ = sim
    assert _reset(probe, object_name='u_block').success
    probe.joint_times.clear()
    cmd = probe.send((-0.2, -0.2), (-0.1, -0.2), speed=0.05)
    probe.result_for(cmd, 60.0)
    positions = np.array([m.position for _, m in probe.joint_times])
    assert len(positions) >= 3 and np.ptp(positions, axis=0).max() > 0.3   # the arm moved
    assert list(probe.joint_times[-1][1].name)[0] == 'shoulder_pan_joint'


def test_scene_image_while_subscribed(sim):
    from sensor_msgs.msg import Image
    from push_perception.ros_io import image_to_rgb
    probe, _ = sim
    images = []
    sub = probe.create_subscription(Image, '/sim/scene_image', images.append, 2)
    try:
        assert probe.spin_until(lambda: len(images) >= 3, 15.0), f'{len(images)} scene images'
    finally:
        probe.destroy_subscription(sub)
    rgb = image_to_rgb(images[-1])
    assert rgb.shape == (240, 320, 3)
    orange = (rgb[:, :, 0] > 200) & (rgb[:, :, 1] > 100) & (rgb[:, :, 1] < 180) & (rgb[:, :, 2] < 60)
    assert orange.sum() > 20                         # the object is in view
    gaps = np.diff([m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in images])
    assert np.all(gaps > 0.3)                        # about 2 Hz, not at the physics rate
