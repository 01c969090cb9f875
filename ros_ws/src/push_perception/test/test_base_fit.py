"""The robot base in `table` from touched points: rigid (Kabsch) and planar fits, residuals,
refusals; the touched-points file of the calibrate command."""
import math

import cv2
import numpy as np
import pytest

from push_perception.base_fit import fit_planar, fit_rigid, load_touched_points
from push_perception.charuco_calibration import BoardSpec, corner_table_points


def transform(rvec, t) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = cv2.Rodrigues(np.asarray(rvec, float))[0]
    T[:3, 3] = t
    return T


# The sim: base_link at (-0.70, 0, 0) in table, `base` = base_link turned by pi about z.
SIM_BASE = transform([0.0, 0.0, math.pi], [-0.70, 0.0, 0.0])


def base_points_of(T_table_base, table_points):
    T = np.linalg.inv(T_table_base)
    return table_points @ T[:3, :3].T + T[:3, 3]


def touched_corners(ids=(0, 8, 54, 62, 31)):
    """Tip positions on board corners: table z = 0 (coplanar points, as touched on a table)."""
    return corner_table_points(BoardSpec())[list(ids)]


def test_rigid_fit_recovers_the_sim_base_from_coplanar_points():
    table = touched_corners()
    fit = fit_rigid(base_points_of(SIM_BASE, table), table)
    assert np.allclose(fit.T_table_base, SIM_BASE, atol=1e-9)
    assert np.linalg.det(fit.T_table_base[:3, :3]) == pytest.approx(1.0)
    assert fit.rms < 1e-9 and fit.max < 1e-9 and fit.method == 'rigid'


def test_rigid_fit_of_a_general_pose_with_noise():
    rng = np.random.default_rng(0)
    T_true = transform([0.02, -0.03, 2.5], [-0.68, 0.03, 0.01])
    table = np.column_stack([rng.uniform(-0.3, 0.3, (8, 2)), rng.uniform(0.0, 0.15, 8)])
    base = base_points_of(T_true, table) + rng.normal(0.0, 0.0005, (8, 3))
    fit = fit_rigid(base, table)
    assert np.linalg.norm(fit.T_table_base[:3, 3] - T_true[:3, 3]) < 0.002
    dR = fit.T_table_base[:3, :3] @ T_true[:3, :3].T
    assert math.degrees(np.linalg.norm(cv2.Rodrigues(dR)[0])) < 0.5
    assert 0.0002 < fit.rms < 0.001 and fit.max >= fit.rms
    assert np.allclose(fit.residuals, np.linalg.norm(
        base @ fit.T_table_base[:3, :3].T + fit.T_table_base[:3, 3] - table, axis=1))


def test_a_mirrored_point_set_still_gets_a_proper_rotation():
    table = touched_corners() + np.array([0.0, 0.0, 1.0]) * [[0.0], [0.1], [0.0], [0.2], [0.05]]
    base = base_points_of(SIM_BASE, table) * np.array([1.0, -1.0, 1.0])    # a reflection
    fit = fit_rigid(base, table)
    assert np.linalg.det(fit.T_table_base[:3, :3]) == pytest.approx(1.0)
    assert fit.max > 0.05                       # no rotation maps a mirror image: large residual


def test_planar_fit_recovers_x_y_z_yaw():
    T_true = transform([0.0, 0.0, 2.9], [-0.71, 0.02, -0.004])
    table = touched_corners()
    fit = fit_planar(base_points_of(T_true, table), table)
    assert np.allclose(fit.T_table_base, T_true, atol=1e-9) and fit.method == 'planar'
    tilted = transform([0.01, 0.0, 2.9], [-0.71, 0.02, -0.004])
    base = base_points_of(tilted, table)
    assert fit_planar(base, table).rms > 10 * max(fit_rigid(base, table).rms, 1e-6)


@pytest.mark.parametrize('fit', [fit_rigid, fit_planar])
def test_too_few_collinear_or_bad_points_are_refused(fit):
    table = touched_corners()
    base = base_points_of(SIM_BASE, table)
    with pytest.raises(ValueError, match='at least 3 touched points, got 2'):
        fit(base[:2], table[:2])
    line = touched_corners((0, 1, 2, 3))            # one row of the board
    with pytest.raises(ValueError, match='collinear in table'):
        fit(base_points_of(SIM_BASE, line), line)
    with pytest.raises(ValueError, match=r'must both be \(N, 3\)'):
        fit(base, table[:4])
    bad = base.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ValueError, match='finite'):
        fit(bad, table)


def test_touched_points_file_with_table_points_and_corner_ids(tmp_path):
    corners = corner_table_points(BoardSpec())
    path = tmp_path / 'points.yaml'
    path.write_text('points:\n'
                    '  - {base: [0.1, 0.2, 0.0], table: [-0.6, -0.2, 0.0]}\n'
                    '  - {base: [0.3, 0.1, 0.01], corner: 5}\n')
    base, table = load_touched_points(path, corners)
    assert np.allclose(base, [[0.1, 0.2, 0.0], [0.3, 0.1, 0.01]])
    assert np.allclose(table, [[-0.6, -0.2, 0.0], corners[5]])
    assert corners[5][2] == 0.0


@pytest.mark.parametrize('text, reason', [
    ('points: 3', "a list 'points'"),
    ('points:\n  - {base: [0, 0, 0]}', "needs 'base' and one of 'table' or 'corner'"),
    ('points:\n  - {base: [0, 0, 0], table: [0, 0, 0], corner: 1}', "one of 'table' or 'corner'"),
    ('points:\n  - {base: [0, 0, 0], corner: 999}', 'corner 999 is not a corner id'),
    ('points:\n  - {base: [0, 0], table: [0, 0, 0]}', 'lists of 3 numbers'),
    ('points: [', 'cannot read the touched points'),
])
def test_a_malformed_touched_points_file_is_refused(tmp_path, text, reason):
    path = tmp_path / 'points.yaml'
    path.write_text(text)
    with pytest.raises(ValueError, match=reason):
        load_touched_points(path, corner_table_points(BoardSpec()))
