"""UR kinematics: FK(IK(T)) = T on random poses of every model, the nearest solution, branches and
singularity measures, and agreement with PyBullet's FK of the sim's UR10 URDF."""
import math

import numpy as np
import pytest

from push_ur.kinematics import DH_PARAMS, JOINT_NAMES, UrKinematics

POS_TOL = 1e-5                    # 0.01 mm
ROT_TOL = math.radians(0.01)      # 0.01 deg


def _wrapped(d):
    return (np.asarray(d) + np.pi) % (2 * np.pi) - np.pi


def _rotation_error(Ra, Rb):
    """Angle (rad) between rotations, stacked (..., 3, 3)."""
    cos = (np.einsum('...ij,...ij->...', Ra, Rb) - 1.0) / 2.0
    return np.arccos(np.clip(cos, -1.0, 1.0))


def _random_joints(kin, rng, n):
    return rng.uniform(kin.lower, kin.upper, (n, 6))


@pytest.mark.parametrize('ur_type', sorted(DH_PARAMS))
def test_every_ik_solution_reproduces_the_pose_and_one_is_the_original(ur_type):
    kin = UrKinematics(ur_type)
    rng = np.random.default_rng(sorted(DH_PARAMS).index(ur_type))
    q = _random_joints(kin, rng, 10_000)
    T = kin.fk(q)
    sols, valid = kin.ik_batch(T)
    assert valid.any(axis=1).all()
    T_back = kin.fk(sols[valid])
    T_ref = np.repeat(T, valid.sum(axis=1), axis=0)
    pos_err = np.linalg.norm(T_back[:, :3, 3] - T_ref[:, :3, 3], axis=1)
    rot_err = _rotation_error(T_back[:, :3, :3], T_ref[:, :3, :3])
    assert pos_err.max() < POS_TOL, pos_err.max()
    assert rot_err.max() < ROT_TOL, np.degrees(rot_err.max())
    # the original joints are among the solutions, modulo 2 pi
    diff = np.abs(_wrapped(sols - q[:, None, :])).max(axis=2)
    diff[~valid] = np.inf
    assert diff.min(axis=1).max() < 1e-6
    # generic poses have all 8 solutions, one per branch
    full = valid.all(axis=1)
    assert full.mean() > 0.5
    branches = kin.branch(sols[full])
    codes = (branches[..., 0] > 0) * 4 + (branches[..., 1] > 0) * 2 + (branches[..., 2] > 0)
    assert np.all(np.sort(codes, axis=1) == np.arange(8))


def test_ik_of_one_pose_keeps_each_joint_within_its_limits():
    lower = np.array([-1.0, -2 * np.pi, -np.pi, -2 * np.pi, 0.0, -2 * np.pi])
    upper = np.array([3.0, 2 * np.pi, np.pi, 2 * np.pi, 2 * np.pi, 2 * np.pi])
    middle = 0.5 * (lower + upper)
    kin = UrKinematics('ur10e', lower=lower, upper=upper)
    rng = np.random.default_rng(7)
    for q in _random_joints(kin, rng, 300):
        T = kin.fk(q)
        sols = kin.ik(T)
        assert kin.within_limits(sols).all()
        assert np.all(np.abs(sols - middle) <= np.pi + 1e-12)      # the copy nearest the middle
        for s in sols:
            assert np.abs(kin.fk(s) - T).max() < 1e-9
        assert np.abs(_wrapped(sols - q)).max(axis=1).min() < 1e-6


def test_ik_nearest_returns_the_joints_near_the_reference():
    kin = UrKinematics('ur10')
    rng = np.random.default_rng(3)
    q = rng.uniform(kin.lower + 0.1, kin.upper - 0.1, (1000, 6))
    q = q[np.all(kin.singularity(q) > 0.1, axis=1)][:500]     # the branches far apart
    ref = q + rng.normal(0.0, 0.01, q.shape)
    for qi, ri in zip(q, ref):
        got = kin.ik_nearest(kin.fk(qi), ri)
        np.testing.assert_allclose(got, qi, atol=1e-7)


def test_ik_nearest_picks_the_2pi_copy_nearest_the_reference_and_respects_limits():
    kin = UrKinematics('ur10')
    q = np.array([-2.5, -1.2, 1.3, -1.6, -1.5, -2.9])
    T = kin.fk(q)
    np.testing.assert_allclose(kin.ik_nearest(T, q + [2 * np.pi, 0, 0, 0, 0, 2 * np.pi]),
                               q + [2 * np.pi, 0, 0, 0, 0, 2 * np.pi], atol=1e-9)
    # with shoulder_pan limited to [-3, 0] the +2 pi copy is out of reach: q itself is nearest
    tight = UrKinematics('ur10', lower=(-3.0, *kin.lower[1:]), upper=(0.0, *kin.upper[1:]))
    got = tight.ik_nearest(T, q + [2 * np.pi, 0, 0, 0, 0, 0])
    assert got[0] == pytest.approx(q[0]) and np.abs(kin.fk(got) - T).max() < 1e-9
    # no solution within limits that exclude every shoulder_pan of the pose
    none = UrKinematics('ur10', lower=(-0.2, *kin.lower[1:]), upper=(-0.1, *kin.upper[1:]))
    assert none.ik_nearest(T, q) is None
    assert len(none.ik(T)) == 0


def test_unreachable_pose_has_no_solution():
    kin = UrKinematics('ur10')
    T = np.eye(4)
    T[:3, 3] = (2.0, 0.0, 0.5)                     # beyond the 1.3 m reach
    assert len(kin.ik(T)) == 0 and kin.ik_nearest(T, np.zeros(6)) is None
    T[:3, 3] = (0.05, 0.0, 0.5)                    # wrist centre inside the d4 cylinder
    T[:3, :3] = np.eye(3)
    assert len(kin.ik(T)) == 0


def test_tool_tip_fk_and_ik():
    tool = np.eye(4)
    tool[:3, 3] = (0.01, -0.02, 0.2)
    kin = UrKinematics('ur10', tool=tool)
    rng = np.random.default_rng(5)
    for q in _random_joints(kin, rng, 50):
        T_tip = kin.fk_tip(q)
        np.testing.assert_allclose(T_tip, kin.fk(q) @ tool, atol=1e-12)
        sols = kin.ik(T_tip, tip=True)
        assert len(sols) > 0
        for s in sols:
            assert np.abs(kin.fk_tip(s) - T_tip).max() < 1e-9
        np.testing.assert_allclose(kin.ik_nearest(T_tip, q, tip=True), q, atol=1e-7)


def test_ik_path_follows_the_nearest_solution_continuously():
    kin = UrKinematics('ur10')
    q0 = np.array([3.0, -1.2, 1.3, -1.6, -1.5, 3.1])
    # a joint path that turns shoulder_pan and wrist_3 past +pi
    Qref = q0 + np.linspace(0.0, 1.0, 200)[:, None] * np.array([0.5, 0.1, -0.1, 0.05, 0.02, 0.6])
    Q, n_ok = kin.ik_path(kin.fk(Qref), q0)
    assert n_ok == len(Qref)
    np.testing.assert_allclose(Q, Qref, atol=1e-7)
    far = kin.fk(Qref)
    far[100:, 0, 3] += 5.0                       # unreachable from point 100 on
    Q, n_ok = kin.ik_path(far, q0)
    assert n_ok == 100 and np.isnan(Q[100:]).all()


def test_singularity_measures_and_branches():
    kin = UrKinematics('ur10')
    dh = kin.dh
    q = np.array([0.3, -1.0, 1.2, -1.7, -1.4, 0.4])
    sing = kin.singularity(q)
    assert sing[0] == pytest.approx(abs(np.sin(q[4]))) and sing[2] == pytest.approx(abs(np.sin(q[2])))
    # the shoulder measure is sqrt(r^2 - d4^2) for the wrist centre's distance r from the base z axis
    rng = np.random.default_rng(11)
    Q = _random_joints(kin, rng, 200)
    p5 = kin.frames(Q)[:, 5, :3, 3]
    r2 = p5[:, 0] ** 2 + p5[:, 1] ** 2
    np.testing.assert_allclose(kin.singularity(Q)[:, 1], np.sqrt(r2 - dh.d4 ** 2), atol=1e-9)
    # at each singularity its measure is 0 and the branch sign is about to flip
    assert kin.singularity(np.array([0.3, -1.0, 1.2, -1.7, 0.0, 0.4]))[0] == pytest.approx(0.0)
    assert kin.singularity(np.array([0.3, -1.0, 0.0, -1.7, -1.4, 0.4]))[2] == pytest.approx(0.0)
    assert kin.branch(q).tolist() == [int(np.sign(dh.a2 * np.cos(q[1]) + dh.a3 * np.cos(q[1] + q[2])
                                              + dh.d5 * np.sin(q[1:4].sum()))), 1, -1]


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match='unknown ur_type'):
        UrKinematics('ur99')
    with pytest.raises(ValueError, match='joint limits'):
        UrKinematics('ur10', lower=(0.0,) * 6, upper=(0.0,) * 6)


def test_fk_and_ik_agree_with_pybullet_on_the_sim_urdf():
    pb = pytest.importorskip('pybullet')
    from push_sim.arm import ur10_urdf_path
    client = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(str(ur10_urdf_path()), useFixedBase=True, physicsClientId=client)
        info = [pb.getJointInfo(body, j, physicsClientId=client)
                for j in range(pb.getNumJoints(body, physicsClientId=client))]
        joint = {i[1].decode(): i[0] for i in info}
        link = {i[12].decode(): i[0] for i in info}
        joints = [joint[n] for n in JOINT_NAMES]
        kin = UrKinematics('ur10')
        rng = np.random.default_rng(2)
        worst_pos = worst_rot = 0.0
        for q in rng.uniform(-np.pi, np.pi, (200, 6)):
            for j, qj in zip(joints, q):
                pb.resetJointState(body, j, qj, physicsClientId=client)
            poses = []
            for name in ('base', 'tool0'):
                state = pb.getLinkState(body, link[name], computeForwardKinematics=True,
                                        physicsClientId=client)
                T = np.eye(4)
                T[:3, :3] = np.reshape(pb.getMatrixFromQuaternion(state[5]), (3, 3))
                T[:3, 3] = state[4]
                poses.append(T)
            T_pb = np.linalg.inv(poses[0]) @ poses[1]
            T_ours = kin.fk(q)
            worst_pos = max(worst_pos, np.abs(T_ours[:3, 3] - T_pb[:3, 3]).max())
            worst_rot = max(worst_rot, np.abs(T_ours[:3, :3] - T_pb[:3, :3]).max())
            sols = kin.ik(T_pb)
            assert len(sols) and np.abs(kin.fk(sols) - T_pb).max() < 1e-6
            if np.all(kin.singularity(q) > 0.05):     # else PyBullet's 1e-7 m moves the joints more
                assert np.abs(_wrapped(sols - q)).max(axis=1).min() < 1e-5
        assert worst_pos < 1e-6, worst_pos
        assert worst_rot < 1e-5, worst_rot
    finally:
        pb.disconnect(client)
