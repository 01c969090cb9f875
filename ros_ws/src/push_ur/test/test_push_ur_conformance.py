"""The driver conformance checks (push_sim/test/driver_conformance.py) against push_ur driving the
sim in `interface:=ur`: the sim publishes the camera side and /joint_states, push_ur answers
/push/command; the reset checks go through push_ur's /push_ur/reset, forwarded to /sim/reset."""
import subprocess
import sys

import pytest

from push_msgs.srv import ResetEpisode

from ur_rig import dc, env, wait_ready  # noqa: E402 (ur_rig puts push_sim/test and tests on the path)
from ros_helpers import sim_command  # noqa: E402
from support.processes import stop  # noqa: E402

DOMAIN_ID = 206
pytestmark = [pytest.mark.ros, pytest.mark.timeout(300)]
QUEUE_DEPTH = 2
MAX_AGE = 60.0          # s: a command may wait for the two pushes ahead of it (10 s of trajectory each)
DRIVER_RESET = '/push_ur/reset'


def driver_cmd() -> str:
    params = ['reset_service:=/sim/reset', f'queue_depth:={QUEUE_DEPTH}',
              f'max_command_age:={MAX_AGE}',
              'result_margin:=60.0']      # the sim, unpaced, runs slower than real time when loaded
    return ' '.join([sys.executable, '-m', 'push_ur.driver_node', '--ros-args',
                     *[a for p in params for a in ('-p', p)]])


@pytest.fixture(scope='module')
def driver(tmp_path_factory):
    log = tmp_path_factory.mktemp('push_ur_conformance') / 'sim.log'
    with open(log, 'w') as out:
        sim = subprocess.Popen(sim_command('interface:=ur', 'mode:=arm',
                                           'object:=j_hook', 'initial_x:=0').split(),
                               env=env(DOMAIN_ID), stdout=out, stderr=subprocess.STDOUT,
                               start_new_session=True)
    try:
        with dc.probed_driver(driver_cmd(), DOMAIN_ID, env=env(DOMAIN_ID)) as (probe, proc):
            wait_ready(probe)
            yield probe, proc
    finally:
        stop(sim)
        print(f'--- sim\n{log.read_text()[-3000:]}')


class TestConformance(dc.DriverConformance):
    QUEUE_DEPTH, MAX_AGE = QUEUE_DEPTH, MAX_AGE

    def reset(self, probe):
        client = probe.create_client(ResetEpisode, DRIVER_RESET)
        assert client.wait_for_service(timeout_sec=10.0), 'no reset service'
        return client.call_async(ResetEpisode.Request(object_name='j_hook'))


def test_push_command_type(driver):
    """push_ur, not the sim, subscribes /push/command (the sim in interface:=ur does not)."""
    subs = driver[0].get_subscriptions_info_by_topic('/push/command')
    assert {s.node_name for s in subs if s.node_name != driver[0].get_name()} == {'push_ur_driver'}
    assert all(s.topic_type == 'push_msgs/msg/PushCommand' for s in subs)
