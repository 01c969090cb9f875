"""tip_position: the tip in base from joint states by name, and the touched-points file it writes
is the one calibrate's base fit reads."""
import numpy as np
import pytest

from push_perception.base_fit import load_touched_points
from push_perception.charuco_calibration import BoardSpec, corner_table_points
from push_ur.kinematics import JOINT_NAMES
from push_ur.push_motion import PARKED, pusher_kinematics
from push_ur.tip_position import append_point, parser, tip_in_base


def test_tip_in_base_maps_the_joints_by_their_prefixed_names():
    names = ['gripper'] + [f'arm_{n}' for n in reversed(JOINT_NAMES)]
    positions = [9.0] + list(reversed(PARKED))
    tip = tip_in_base('ur10', 0.2, names, positions, 'arm_')
    assert np.allclose(tip, pusher_kinematics('ur10', 0.2).fk_tip(np.array(PARKED))[:3, 3])
    # the tip is 20 cm along tool0's z: the tool length moves it
    assert np.linalg.norm(tip_in_base('ur10', 0.3, names, positions, 'arm_') - tip) == pytest.approx(0.1)


def test_missing_joints_are_refused_by_name():
    with pytest.raises(ValueError, match='lack the arm'):
        tip_in_base('ur10', 0.2, list(JOINT_NAMES[:5]), [0.0] * 5)


def test_appended_points_are_read_by_the_base_fit(tmp_path):
    path = tmp_path / 'points.yaml'
    assert append_point(path, (0.1, 0.2, 0.3), corner=12) == 1
    assert append_point(path, (0.4, 0.5, 0.6), table_xyz=(0.0, 0.1, 0.0)) == 2
    assert append_point(path, (0.7, 0.5, 0.6), corner=3) == 3
    corners = corner_table_points(BoardSpec())
    base, table = load_touched_points(path, corners)
    assert np.allclose(base, [(0.1, 0.2, 0.3), (0.4, 0.5, 0.6), (0.7, 0.5, 0.6)])
    assert np.allclose(table, [corners[12], (0.0, 0.1, 0.0), corners[3]])


def test_append_needs_where_the_point_is_in_table():
    with pytest.raises(SystemExit):
        parser().parse_args(['--corner', '1', '--table', '0', '0', '0'])
