"""Runs the driver conformance checks against DRIVER_CMD (default: the sim in fast mode).

A custom driver states its queue depth and maximum command age in DRIVER_QUEUE_DEPTH and
DRIVER_MAX_COMMAND_AGE, and its reset service (push_msgs/srv/ResetEpisode) in DRIVER_RESET.
"""
import os

import pytest

import driver_conformance as dc
from push_msgs.srv import ResetEpisode
from ros_helpers import sim_command, sim_env

DOMAIN_ID = 161
pytestmark = [pytest.mark.ros, pytest.mark.timeout(240)]
CUSTOM = os.environ.get('DRIVER_CMD')
QUEUE_DEPTH = int(os.environ.get('DRIVER_QUEUE_DEPTH', 2))
MAX_AGE = float(os.environ.get('DRIVER_MAX_COMMAND_AGE', 10.0))   # the sim's default


@pytest.fixture(scope='module')
def driver():
    # initial_x:=0 is an integer for a double parameter: the driver must take it.
    cmd = CUSTOM or sim_command('mode:=fast', 'real_time:=true', 'object:=j_hook', 'initial_x:=0',
                                f'queue_depth:={QUEUE_DEPTH}', f'max_command_age:={MAX_AGE}')
    with dc.probed_driver(cmd, DOMAIN_ID, env=None if CUSTOM else sim_env()) as probe_and_proc:
        yield probe_and_proc


class TestConformance(dc.DriverConformance):
    QUEUE_DEPTH, MAX_AGE = QUEUE_DEPTH, MAX_AGE

    def reset(self, probe):
        client = probe.create_client(ResetEpisode, os.environ.get('DRIVER_RESET', '/sim/reset'))
        assert client.wait_for_service(timeout_sec=10.0), 'no reset service'
        return client.call_async(ResetEpisode.Request(object_name='' if CUSTOM else 'j_hook'))
