"""push_ur against the sim playing ur_robot_driver (`interface:=ur`), over DDS.

One sim and three push_ur drivers for the module: the main one on the default
scaled_joint_trajectory_controller (/push/command, /push/result), and one each on
joint_trajectory_controller and passthrough_trajectory_controller whose command and result
topics are remapped (/push/command_<tag>, /push/result_<tag>), so that they never take the main
one's commands. Faults come from the sim's /sim/ services.
"""
import pathlib
import subprocess
import sys

import numpy as np
import pytest
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from std_srvs.srv import Trigger

from trajectory_msgs.msg import JointTrajectory

from push_msgs.msg import PushCommand, PushResult
from push_msgs.srv import ResetEpisode, SetSpeedScaling

from ur_rig import dc, env, wait_ready  # noqa: E402 (ur_rig puts push_sim/test and tests on the path)
from ros_helpers import sim_command  # noqa: E402
from support.processes import stop  # noqa: E402

DOMAIN_ID = 205
pytestmark = [pytest.mark.ros, pytest.mark.timeout(240)]
EXTRA = {'jtc': 'joint_trajectory_controller', 'passthrough': 'passthrough_trajectory_controller'}
# result_margin: the sim steps as fast as it can, which on a loaded machine is slower than real time
DRIVER = ['reset_service:=/sim/reset', 'speed_scaling_timeout:=2.0', 'result_margin:=60.0']


def driver_command(*params, remaps=()) -> list:
    args = [a for p in params for a in ('-p', p)] + [a for r in remaps for a in ('-r', r)]
    return [sys.executable, '-m', 'push_ur.driver_node', '--ros-args', *args]


def start(args, log: pathlib.Path) -> subprocess.Popen:
    with open(log, 'w') as out:
        return subprocess.Popen(args, env=env(DOMAIN_ID), stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)


def subscribe(probe) -> None:
    """The extra drivers' results and the planned trajectories, on the probe."""
    for tag in EXTRA:
        probe.create_subscription(PushResult, f'/push/result_{tag}', probe.results.append,
                                  dc.RELIABLE)
    probe.trajectories = []
    probe.create_subscription(JointTrajectory, '/push_ur/planned_trajectory',
                              probe.trajectories.append, dc.RELIABLE)


@pytest.fixture(scope='module')
def rig(tmp_path_factory):
    logs = tmp_path_factory.mktemp('push_ur_on_sim')
    sim = start(sim_command('interface:=ur', 'mode:=arm', 'object:=j_hook', 'initial_x:=0.0',
                            'seed:=3', 'mask_rate:=4.0').split(), logs / 'sim.log')
    extras = {tag: start(driver_command(f'controller:={name}', *DRIVER,
                                        remaps=[f'/push/command:=/push/command_{tag}',
                                                f'/push/result:=/push/result_{tag}',
                                                f'/push_ur/reset:=/push_ur_{tag}/reset',
                                                f'__node:=push_ur_driver_{tag}']),
                         logs / f'driver_{tag}.log') for tag, name in EXTRA.items()}
    try:
        with dc.probed_driver(' '.join(driver_command(*DRIVER)), DOMAIN_ID, env=env(DOMAIN_ID),
                              setup=subscribe) as (probe, proc):
            for topic in ['/push/command'] + [f'/push/command_{tag}' for tag in EXTRA]:
                wait_ready(probe, topic)
            yield probe, proc
    finally:
        for proc in [sim, *extras.values()]:
            stop(proc)
        for log in sorted(logs.iterdir()):
            print(f'--- {log.name}\n{log.read_text()[-2500:]}')


@pytest.fixture
def probe(rig):
    probe, proc = rig
    yield probe
    call(probe, Trigger, '/sim/start_program', Trigger.Request())
    call(probe, SetSpeedScaling, '/sim/set_speed_scaling', SetSpeedScaling.Request(percent=100.0))
    # the arm back at its parked pose and the object at the start (forwarded to /sim/reset)
    reset = call(probe, ResetEpisode, '/push_ur/reset', ResetEpisode.Request(object_name='j_hook'))
    assert reset.success, reset.message
    assert proc.poll() is None, 'the driver died'


def call(probe, srv_type, name, request, timeout=20.0):
    client = probe.create_client(srv_type, name)
    try:
        assert client.wait_for_service(timeout_sec=timeout), f'{name} not available'
        future = client.call_async(request)
        assert probe.spin_until(future.done, timeout), f'{name} did not answer'
        return future.result()
    finally:
        probe.destroy_client(client)


def object_xy(probe) -> np.ndarray:
    n = len(probe.masks)
    assert probe.spin_until(lambda: len(probe.masks) > n and probe.info and probe.camera_pose, 10.0)
    return probe.object_xy(probe.masks[-1])


def push_through(probe, topic='/push/command', timeout=60.0):
    """Push the object 1 cm past its centroid along +x; (result, centroid before)."""
    before = object_xy(probe)
    msg = probe.command((max(before[0] - 0.12, -0.34), before[1]), (before[0] + 0.01, before[1]))
    pub = probe.command_pub if topic == '/push/command' else probe.create_publisher(
        PushCommand, topic, dc.RELIABLE)
    if pub is not probe.command_pub:
        probe.spin_until(lambda: pub.get_subscription_count() >= 1, 5.0)
    pub.publish(msg)
    return probe.result_for(msg.id, timeout), before


def mask_with_stamp(probe, stamp):
    assert probe.spin_until(lambda: any(m.header.stamp == stamp for m in probe.masks), 10.0), \
        'no mask with the stamp PushResult.mask_stamp'
    return next(m for m in probe.masks if m.header.stamp == stamp)


def test_push_moves_the_object(probe):
    result, before = push_through(probe)
    assert result.status == PushResult.EXECUTED, result.reason
    moved = probe.object_xy(mask_with_stamp(probe, result.mask_stamp)) - before
    assert moved[0] > 0.01, f'the object moved {moved} m'


@pytest.mark.parametrize('tag', sorted(EXTRA))
def test_other_controllers_push(probe, tag):
    result, before = push_through(probe, f'/push/command_{tag}')
    assert result.status == PushResult.EXECUTED, result.reason
    moved = probe.object_xy(mask_with_stamp(probe, result.mask_stamp)) - before
    assert moved[0] > 0.01, f'the object moved {moved} m'


def _fault_mid_push(probe, fault, timeout=60.0) -> PushResult:
    start, end = probe.free_segment(0.04)
    msg = probe.command(start, end, speed=0.01)                # 4 s of pushing
    n = len(probe.joint_times)
    probe.command_pub.publish(msg)
    assert probe.spin_until(lambda: moving(probe, n), 20.0), 'the arm did not start moving'
    fault()
    return probe.result_for(msg.id, timeout)


def moving(probe, since: int) -> bool:
    recent = probe.joint_times[since:]
    return len(recent) >= 2 and np.abs(np.subtract(recent[-1][1].position,
                                                   recent[0][1].position)).max() > 0.05


def test_program_stop_fails(probe):
    r = _fault_mid_push(probe, lambda: call(probe, Trigger, '/sim/stop_program', Trigger.Request()))
    assert r.status == PushResult.FAILED and 'program' in r.reason and 'stop' in r.reason, r.reason


def test_protective_stop_fails(probe):
    r = _fault_mid_push(probe, lambda: call(probe, Trigger, '/sim/protective_stop', Trigger.Request()))
    assert r.status == PushResult.FAILED and r.reason, r.reason


def test_speed_scaling_held_at_zero_fails(probe):
    r = _fault_mid_push(probe, lambda: call(probe, SetSpeedScaling, '/sim/set_speed_scaling',
                                            SetSpeedScaling.Request(percent=0.0)))
    assert r.status == PushResult.FAILED and 'speed scaling at 0' in r.reason, r.reason


def test_not_running_rejected(probe):
    call(probe, Trigger, '/sim/stop_program', Trigger.Request())
    start, end = probe.free_segment(0.04)
    probe.spin_until(lambda: False, 0.5)
    r = probe.result_for(probe.send(start, end), 20.0)
    assert r.status == PushResult.REJECTED and 'robot program not running' in r.reason, r.reason


def test_dry_run_leaves_the_joints(probe):
    set_dry_run(probe, True)
    try:
        n_traj = len(probe.trajectories)
        start, end = probe.free_segment(0.04)
        n = len(probe.joint_times)
        r = probe.result_for(probe.send(start, end), 30.0)
        assert r.status == PushResult.REJECTED and r.reason.startswith('dry run'), r.reason
        probe.spin_until(lambda: False, 1.0)
        seen = np.array([m.position for _, m in probe.joint_times[n:]])
        assert len(seen) > 5 and np.abs(seen - seen[0]).max() < 1e-3, 'the arm moved in a dry run'
        assert probe.spin_until(lambda: len(probe.trajectories) > n_traj, 5.0)
    finally:
        set_dry_run(probe, False)


def set_dry_run(probe, value: bool) -> None:
    request = SetParameters.Request(parameters=[Parameter(
        name='dry_run', value=ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=value))])
    response = call(probe, SetParameters, '/push_ur_driver/set_parameters', request)
    assert response.results[0].successful, response.results[0].reason
