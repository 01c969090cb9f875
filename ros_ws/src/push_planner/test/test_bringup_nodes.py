"""bringup's node lists for each robot and camera mode, and the options it refuses (in-process)."""
import argparse

import pytest

from push_planner.nodes import bringup


def parsed(*argv: str) -> argparse.Namespace:
    return bringup.build_parser().parse_args(list(argv))


def names(args, calibration='cal.yaml') -> list[tuple[str, list[str]]]:
    return [(f'{pkg}/{exe}', params) for (pkg, exe), params in bringup.nodes(args, calibration)]


def test_default_graph_is_the_sim_driving_itself():
    assert [n for n, _ in names(parsed())] == [
        'push_sim/sim', 'push_perception/perception', 'push_planner/ppe', 'push_planner/planner']
    assert dict(names(parsed()))['push_sim/sim'] == []


def test_robot_ur_puts_push_ur_between_the_sim_playing_the_driver_and_the_planner():
    graph = dict(names(parsed('--robot', 'ur', '--sim-args', 'object:=arrow')))
    assert graph['push_sim/sim'] == ['interface:=ur', 'mode:=arm', 'object:=arrow']
    assert graph['push_ur/driver'] == ['reset_service:=/sim/reset']
    assert 'push_perception/rgbd_mask' not in graph


def test_robot_ur_without_the_sim_has_no_reset_forwarding():
    graph = names(parsed('--robot', 'ur', '--no-sim', '--ur-args', 'ur_type:=ur10e'), None)
    assert [n for n, _ in graph][:1] == ['push_ur/driver']
    assert dict(graph)['push_ur/driver'] == ['ur_type:=ur10e']


def test_camera_rgbd_adds_rgbd_mask_with_the_calibration():
    graph = dict(names(parsed('--robot', 'ur', '--camera', 'rgbd'), calibration='/x/cal.yaml'))
    assert graph['push_sim/sim'] == ['interface:=ur', 'mode:=arm', 'camera:=rgbd']
    assert graph['push_perception/rgbd_mask'] == ['calibration:=/x/cal.yaml', 'reliable_input:=true']
    graph = dict(names(parsed('--robot', 'ur', '--camera', 'rgbd', '--no-sim', '--calibration',
                              'c.yaml'), 'c.yaml'))
    assert graph['push_ur/driver'] == ['calibration:=c.yaml']     # the robot base measured in it
    assert graph['push_perception/rgbd_mask'] == ['calibration:=c.yaml']


@pytest.mark.parametrize('argv, reason', [
    (['--camera', 'rgbd'], 'needs --robot ur'),
    (['--robot', 'ur', '--camera', 'rgbd', '--no-sim'], 'needs --calibration FILE'),
    (['--robot', 'ur', '--calibration', '/no/such/file.yaml'], 'no calibration file'),
])
def test_refused_combinations(argv, reason):
    assert reason in bringup.check_args(parsed(*argv))


def test_refusal_exits_1_with_the_reason(capsys):
    assert bringup.main(['--camera', 'rgbd']) == 1
    assert 'needs --robot ur' in capsys.readouterr().err
