"""Runs the driver conformance checks against DRIVER_CMD (default: the sim in fast mode)."""
import os

import pytest

pytest.importorskip('rclpy')

import driver_conformance as dc  # noqa: E402
from ros_helpers import sim_command, sim_env  # noqa: E402

DOMAIN_ID = 41
pytestmark = [pytest.mark.ros, pytest.mark.timeout(180)]


@pytest.fixture(scope='module')
def driver():
    custom = os.environ.get('DRIVER_CMD')
    with dc.probed_driver(custom or sim_command('mode:=fast', 'object:=j_hook'), DOMAIN_ID,
                          env=None if custom else sim_env()) as probe_and_proc:
        yield probe_and_proc


def test_qos(driver):
    dc.check_qos(driver[0])


def test_latched_camera_pose(driver):
    dc.check_latched_camera_pose(driver[0])


def test_mask_and_camera(driver):
    dc.check_mask_and_camera(driver[0])


def test_joint_states(driver):
    dc.check_joint_states(driver[0])


def test_push_moves_object(driver):
    dc.check_push_moves_object(driver[0])


def test_rejections(driver):
    dc.check_rejections(*driver)


def test_no_truth_under_push(driver):
    dc.check_no_truth_under_push(driver[0])
