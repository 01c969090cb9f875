"""The trajectory of one push: continuity, the straight push line and the joint limits over the
whole workspace, and every rejection reason on a crafted input."""
import math
import re

import numpy as np
import pytest

from push_ur.push_motion import (PARKED, SIM_BASE_IN_TABLE, MotionError, MotionLimits,
                                 plan_push, pusher_kinematics)

LIM = MotionLimits()
KIN = pusher_kinematics('ur10')
POINT = re.compile(r'at \(-?\d+\.\d{3}, -?\d+\.\d{3}, -?\d+\.\d{3}\) in table: ')


def _pose(rotation, translation):
    T = np.eye(4)
    T[:3, :3] = rotation
    T[:3, 3] = translation
    return T


def _rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _table(kin, Q, base=SIM_BASE_IN_TABLE):
    p = kin.fk_tip(Q)[:, :3, 3]
    return p @ base[:3, :3].T + base[:3, 3]


def _check_motion(kin, m, q0, start, end, speed, height):
    P, V, t = m.positions, m.velocities, m.times
    legs = m.legs
    assert list(legs) == ['approach', 'descend', 'push', 'settle', 'lift', 'retreat']
    assert m.joint_names[0] == 'shoulder_pan_joint' and len(m.joint_names) == 6
    # ends: q0 at t = 0, parked at the end, at rest at both
    np.testing.assert_allclose(P[0], q0, atol=1e-12)
    np.testing.assert_allclose(P[-1], PARKED, atol=1e-12)
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    assert not V[0].any() and not V[-1].any()
    assert legs['approach'][0] == 0 and legs['retreat'][1] == len(P) - 1
    names = list(legs)
    for a, b in zip(names[:-1], names[1:]):
        assert legs[a][1] == legs[b][0]                  # consecutive legs share their boundary
        assert not V[legs[a][1]].any()                   # and stop there
    assert kin.within_limits(P).all()
    # small joint steps everywhere; straight legs on one branch
    steps = np.abs(np.diff(P, axis=0)).max(axis=1)
    assert steps.max() < 0.05
    first, last = legs['descend'][0], legs['lift'][1]
    assert (kin.branch(P[first:last + 1]) == kin.branch(P[first])).all()
    # the push: tip on the line at push height, samples and midpoints, at the commanded speed
    a, b = legs['push']
    d = np.array([*end, 0.0]) - np.array([*start, 0.0])
    for Q in (P[a:b + 1], 0.5 * (P[a:b] + P[a + 1:b + 1])):
        tip = _table(kin, Q)
        rel = tip - np.array([*start, LIM.push_height])
        along = rel @ d / (d @ d)
        off = np.linalg.norm(rel - along[:, None] * d, axis=1)
        assert off.max() < 1e-3 and along.min() > -1e-9 and along.max() < 1 + 1e-9
    np.testing.assert_allclose(m.tip_path[a], [*start, LIM.push_height], atol=1e-9)
    np.testing.assert_allclose(m.tip_path[b], [*end, LIM.push_height], atol=1e-9)
    tip_speed = np.linalg.norm(np.diff(m.tip_path[a:b + 1], axis=0), axis=1) / np.diff(t[a:b + 1])
    assert tip_speed.max() < speed * (1 + 1e-9) and tip_speed.max() > speed * (1 - 1e-6)
    # the settle holds the end point
    s0, s1 = legs['settle']
    np.testing.assert_array_equal(P[s0], P[s1])
    assert t[s1] - t[s0] == pytest.approx(LIM.settle_time)
    # above the object when moving over it
    z_above = LIM.push_height + max(LIM.min_above, height + LIM.clearance)
    assert m.tip_path[legs['descend'][0], 2] == pytest.approx(z_above)
    # joint velocity and acceleration limits, from finite differences
    dt = np.diff(t)
    v = np.diff(P, axis=0) / dt[:, None]
    acc = np.diff(v, axis=0) / (0.5 * (dt[1:] + dt[:-1]))[:, None]
    assert np.all(np.abs(v) <= np.array(LIM.max_velocity) * (1 + 1e-9))
    assert np.all(np.abs(acc) <= np.array(LIM.max_acceleration) * (1 + 1e-6))
    for leg in ('approach', 'retreat'):
        a, b = legs[leg]
        assert np.all(np.abs(v[a:b]) <= np.array(LIM.free_velocity) * (1 + 1e-9))


def test_pushes_over_the_whole_workspace_plan_continuously():
    rng = np.random.default_rng(0)
    grid = np.linspace(-0.3, 0.3, 7)
    done = 0
    for x in grid:
        for y in grid:
            for k in range(8):
                angle = k * math.pi / 4
                length = 0.05 if (k + done) % 2 else 0.10
                start = np.array([x, y])
                end = start + length * np.array([math.cos(angle), math.sin(angle)])
                height = rng.uniform(0.02, 0.08)
                m = plan_push(KIN, PARKED, start, end, 0.05, height)
                _check_motion(KIN, m, np.array(PARKED), start, end, 0.05, height)
                done += 1
    assert done == 7 * 7 * 8


def test_a_push_from_above_the_end_of_another_and_at_other_speeds():
    first = plan_push(KIN, PARKED, (0.1, 0.1), (0.15, 0.1), 0.05, 0.05)
    q0 = first.positions[first.legs['lift'][1]]
    for speed in (0.005, 0.1, 0.2):
        m = plan_push(KIN, q0, (-0.2, -0.1), (-0.12, -0.15), speed, 0.03)
        _check_motion(KIN, m, q0, (-0.2, -0.1), (-0.12, -0.15), speed, 0.03)


def test_a_tall_object_raises_the_approach():
    m = plan_push(KIN, PARKED, (0.0, 0.0), (0.05, 0.0), 0.05, 0.2)
    a, b = m.legs['descend']
    assert m.tip_path[a, 2] == pytest.approx(0.005 + 0.2 + 0.06)
    assert m.tip_path[m.legs['approach'][0]:m.legs['approach'][1] + 1, 2].min() > 0.2


def _reject(match, *args, kin=KIN, q0=PARKED, **kwargs):
    with pytest.raises(MotionError, match=match) as err:
        plan_push(kin, q0, *args, **kwargs)
    return err.value.reason


def test_an_unreachable_point_is_rejected_naming_it():
    reason = _reject('no IK solution: the pusher cannot reach it', (2.0, 0.0), (2.1, 0.0), 0.05, 0.05)
    assert reason.startswith('at (2.000, 0.000, 0.125) in table')


def test_a_line_that_stretches_the_arm_hits_the_elbow_margin():
    reason = _reject('elbow singularity', (0.3, 0.0), (0.9, 0.0), 0.05, 0.05)
    assert POINT.match(reason)
    x = float(reason[4:].split(',')[0])
    assert 0.3 < x < 0.9


def test_a_line_near_the_base_axis_hits_the_shoulder_margin():
    base = _pose(np.diag([-1.0, -1.0, 1.0]), (-0.25, 0.0, 0.0))
    reason = _reject('shoulder singularity', (0.0, 0.0), (-0.1, 0.0), 0.05, 0.05, base_in_table=base)
    assert POINT.match(reason)


# A wall-mounted arm (base z along -y of table): its tool axis is horizontal in `base`, and with
# shoulder_pan near 0 the wrist is singular where tool0 is d4 + d6 below the base's height, here
# in the middle of the descent.
WALL = _pose(_rx(math.pi / 2), (-0.5, 0.5, 0.521))
WALL_KIN = pusher_kinematics('ur10', lower=(-1.0, *KIN.lower[1:]), upper=(1.0, *KIN.upper[1:]))


def test_a_path_through_a_wrist_singularity_is_rejected():
    reason = _reject('wrist singularity', (0.0, 0.0), (0.08, 0.0), 0.05, 0.05, kin=WALL_KIN,
                     base_in_table=WALL)
    assert reason.startswith('at (0.000, 0.000, ')


def test_without_margins_the_branch_change_is_rejected():
    no_margins = MotionLimits(wrist_margin=0.0, shoulder_margin=0.0, elbow_margin=0.0)
    reason = _reject('the wrist branch of the IK solution changes', (0.0, 0.0), (0.08, 0.0), 0.05,
                     0.05, kin=WALL_KIN, base_in_table=WALL, limits=no_margins)
    z = float(reason[4:].split(')')[0].split(',')[2])
    assert 0.005 < z < 0.125


def test_a_joint_that_would_leave_its_limits_is_rejected():
    lower, upper = KIN.lower.copy(), KIN.upper.copy()
    m = plan_push(KIN, PARKED, (0.0, -0.1), (0.0, 0.1), 0.05, 0.05)
    above_start = m.positions[m.legs['descend'][0]]
    lower[0], upper[0] = above_start[0] - 0.05, above_start[0] + 0.05
    tight = pusher_kinematics('ur10', lower=lower, upper=upper)
    reason = _reject('shoulder_pan_joint would leave its limits', (0.0, -0.1), (0.0, 0.1), 0.05,
                     0.05, kin=tight, q0=above_start, limits=MotionLimits(parked=above_start))
    assert POINT.match(reason)


def test_a_joint_jump_is_rejected():
    _reject(r'jumps 0\.\d+ rad from the previous sample', (0.0, 0.0), (0.1, 0.0), 0.05, 0.05,
            limits=MotionLimits(max_joint_step=1e-4))


def test_a_tip_off_the_line_between_samples_is_rejected():
    _reject('the tip leaves the line by', (0.0, 0.0), (0.1, 0.0), 0.05, 0.05,
            limits=MotionLimits(max_deviation=1e-9))


def test_a_link_below_its_minimum_height_is_rejected():
    _reject('the wrist_1 axis would be at z = 0.3', (0.0, 0.0), (0.1, 0.0), 0.05, 0.05,
            limits=MotionLimits(min_link_height=0.32))


def test_a_push_faster_than_the_joints_allow_is_rejected():
    reason = _reject('the joint limits cap the push speed', (0.0, 0.0), (0.1, 0.0), 5.0, 0.05)
    assert POINT.match(reason)


def test_a_joint_move_that_sweeps_the_tip_over_the_table_is_rejected():
    low = plan_push(KIN, PARKED, (0.2, 0.2), (0.25, 0.2), 0.05, 0.05)
    q_low = low.positions[low.legs['push'][0]]          # the tip at push height at (0.2, 0.2)
    _reject('the move to above the start brings the tip to', (-0.2, -0.2), (-0.15, -0.2), 0.05,
            0.05, q0=q_low)


def test_bad_inputs_are_rejected():
    _reject('6 finite angles', (0.0, 0.0), (0.1, 0.0), 0.05, 0.05, q0=(0.0, 1.0))
    _reject('outside the joint limits', (0.0, 0.0), (0.1, 0.0), 0.05, 0.05,
            q0=(0.0, -2.3, 4.0, -0.671, -1.5708, 0.0))
    _reject('finite', (np.nan, 0.0), (0.1, 0.0), 0.05, 0.05)
    _reject('zero-length push', (0.1, 0.0), (0.1, 0.0), 0.05, 0.05)
    _reject('not positive', (0.0, 0.0), (0.1, 0.0), 0.0, 0.05)
    _reject('not a length', (0.0, 0.0), (0.1, 0.0), 0.05, -1.0)
    _reject('parked pose', (0.0, 0.0), (0.1, 0.0), 0.05, 0.05,
            limits=MotionLimits(parked=(0.0, -2.3, 4.0, -0.671, -1.5708, 0.0)))
