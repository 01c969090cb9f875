"""TrajectoryFollower in an arm-mode PushWorld: timing, speed scaling, validation, faults."""
import math

import numpy as np
import pytest

from push_sim import objects
from push_sim import trajectory_follower as tf
from push_sim.arm import HOME, JOINT_NAMES
from push_sim.world import TIME_STEP, PushWorld

BOX = objects.spec_from_dict({'name': 'box', 'shape': 'polygon', 'height': 0.04, 'mass': 0.4,
                              'friction': 0.5, 'pcom': [0.0, 0.0],
                              'vertices': [[-0.06, -0.025], [0.06, -0.025], [0.06, 0.025],
                                           [-0.06, 0.025]]})
TARGET = np.array(HOME) + (0.4, 0.3, -0.3, 0.2, 0.3, -0.5)


@pytest.fixture(scope='module')
def module_world():
    w = PushWorld('arm')
    yield w
    w.close()


@pytest.fixture
def world(module_world):
    module_world.reset(BOX, (0.0, 0.0, 0.0))
    return module_world


def _trajectory(points, names=JOINT_NAMES):
    return tf.parse_trajectory(names, points, JOINT_NAMES)


def _to_target(duration=2.0, velocities=False):
    """HOME -> TARGET in `duration` s, through a midpoint (with velocities: a cubic path)."""
    mid = (np.array(HOME) + TARGET) / 2
    rate = (TARGET - np.array(HOME)) / duration
    return _trajectory([(duration / 2, mid, rate * 1.5 if velocities else []),
                        (duration, TARGET, np.zeros(6) if velocities else [])])


def _follow(follower, scaling=100.0, limit=20000):
    for _ in range(limit):
        outcome = follower.step(scaling)
        if outcome is not None:
            return outcome
    raise AssertionError('the trajectory did not end')


@pytest.mark.parametrize('velocities', [False, True])
def test_points_are_followed_in_time_without_jumps(world, velocities):
    follower = tf.TrajectoryFollower(world, _to_target(2.0, velocities))
    q_prev, tip_prev = world.joint_state()[1], world.arm.tip_position()
    worst_q = worst_tip = 0.0
    outcome = None
    while outcome is None:
        outcome = follower.step()
        q, tip = world.joint_state()[1], world.arm.tip_position()
        worst_q = max(worst_q, float(np.abs(q - q_prev).max()))
        worst_tip = max(worst_tip, float(np.linalg.norm(tip - tip_prev)))
        q_prev, tip_prev = q, tip
    assert outcome == tf.Outcome(tf.SUCCESSFUL)
    np.testing.assert_allclose(world.joint_state()[1], TARGET, atol=tf.GOAL_TOLERANCE)
    assert 2.0 <= follower.time < 2.0 + tf.GOAL_TIME_TOLERANCE      # ended on time, not before
    assert worst_q < 0.01 and worst_tip < 0.01                      # rad, m per 1/240 s step
    assert np.abs(follower.error[0]).max() < tf.GOAL_TOLERANCE


def test_cubic_sampling_meets_the_points_and_their_velocities():
    traj = _trajectory([(0.0, np.zeros(6), np.zeros(6)), (1.0, np.ones(6), np.full(6, 2.0))])
    q, v = traj.sample(1.0 - 1e-9)
    np.testing.assert_allclose(q, 1.0, atol=1e-6)
    np.testing.assert_allclose(v, 2.0, atol=1e-6)
    q, v = traj.sample(0.5)
    np.testing.assert_allclose(q, 0.5 + 0.25 * (0.0 - 2.0) / 2, atol=1e-9)   # Hermite at s = 1/2
    linear = _trajectory([(1.0, np.ones(6), []), (3.0, np.full(6, 3.0), [])])
    np.testing.assert_allclose(linear.sample(2.0)[0], 2.0)
    np.testing.assert_allclose(linear.sample(2.0)[1], 1.0)
    np.testing.assert_allclose(linear.sample(9.0)[1], 0.0)               # at rest after the end


def test_joint_names_in_any_order_are_mapped(world):
    order = [5, 2, 0, 4, 1, 3]
    names = [JOINT_NAMES[i] for i in order]
    follower = tf.TrajectoryFollower(world, _trajectory([(1.5, TARGET[order], [])], names))
    assert _follow(follower).ok
    np.testing.assert_allclose(world.joint_state()[1], TARGET, atol=tf.GOAL_TOLERANCE)


def test_half_speed_takes_twice_the_sim_time(world):
    full = tf.TrajectoryFollower(world, _to_target(2.0))
    assert _follow(full, 100.0).ok
    world.reset(BOX, (0.0, 0.0, 0.0))
    half = tf.TrajectoryFollower(world, _to_target(2.0))
    assert _follow(half, 50.0).ok
    assert half.steps * TIME_STEP == pytest.approx(2 * full.steps * TIME_STEP, rel=0.03)
    assert full.steps * TIME_STEP == pytest.approx(2.0, abs=0.1)


def test_zero_scaling_holds_the_arm_and_the_goal_resumes(world):
    follower = tf.TrajectoryFollower(world, _to_target(2.0))
    for _ in range(120):                                   # half a second at full speed
        assert follower.step(100.0) is None
    held, at = world.joint_state()[1], follower.time
    for _ in range(240):                                   # a second paused
        assert follower.step(0.0) is None
    assert follower.time == at
    assert np.abs(world.joint_state()[1] - held).max() < 2e-3
    assert _follow(follower, 100.0).ok
    np.testing.assert_allclose(world.joint_state()[1], TARGET, atol=tf.GOAL_TOLERANCE)


def test_an_unscaled_controller_under_speed_scaling_loses_its_path(world):
    follower = tf.TrajectoryFollower(world, _to_target(1.5), scaled=False)
    outcome = _follow(follower, 30.0)
    assert outcome.code == tf.PATH_TOLERANCE_VIOLATED and 'off its path' in outcome.reason


@pytest.mark.parametrize('names, points, code, reason', [
    (['shoulder_pan_joint', 'bogus', *JOINT_NAMES[2:]], [(1.0, HOME, [])], tf.INVALID_JOINTS,
     "unknown ['bogus']"),
    (JOINT_NAMES[:5], [(1.0, HOME[:5], [])], tf.INVALID_JOINTS, "missing ['wrist_3_joint']"),
    ([JOINT_NAMES[0], *JOINT_NAMES[:5]], [(1.0, HOME, [])], tf.INVALID_JOINTS, 'duplicate'),
    (JOINT_NAMES, [], tf.INVALID_GOAL, 'no points'),
    (JOINT_NAMES, [(2.0, HOME, []), (1.0, HOME, [])], tf.INVALID_GOAL, 'must increase'),
    (JOINT_NAMES, [(1.0, HOME, []), (1.0, HOME, [])], tf.INVALID_GOAL, 'must increase'),
    (JOINT_NAMES, [(1.0, (math.nan, *HOME[1:]), [])], tf.INVALID_GOAL, 'NaN'),
    (JOINT_NAMES, [(1.0, HOME[:4], [])], tf.INVALID_GOAL, '4 positions'),
    (JOINT_NAMES, [(1.0, HOME, [0.0] * 6), (2.0, HOME, [])], tf.INVALID_GOAL, 'some points'),
])
def test_malformed_trajectories_are_refused_with_reasons(names, points, code, reason):
    with pytest.raises(tf.TrajectoryError) as refused:
        tf.parse_trajectory(names, points, JOINT_NAMES)
    assert refused.value.code == code and reason in str(refused.value), str(refused.value)


def test_limits_and_a_far_first_point_are_refused(world):
    q, lower, upper = world.joint_state()[1], world.arm.lower, world.arm.upper
    elbow_out = np.array(HOME)
    elbow_out[2] = 3.5                                           # the elbow's limit is pi
    cases = {'outside its limits': _trajectory([(1.0, HOME, []), (2.0, elbow_out, [])]),
             'from the current': _trajectory([(1.0, np.array(HOME) + (0.0, 0.2, 0, 0, 0, 0), [])])}
    for reason, traj in cases.items():
        with pytest.raises(tf.TrajectoryError) as refused:
            tf.check_start(traj, q, lower, upper)
        assert refused.value.code == tf.INVALID_GOAL and reason in str(refused.value)
    tf.check_start(_trajectory([(1.0, np.array(HOME) + 0.05, [])]), q, lower, upper)


def test_header_stamps():
    now = 1_000_000_000_000
    assert tf.start_delay(0, now) == 0.0
    assert tf.start_delay(now + 300_000_000, now) == pytest.approx(0.3)
    assert tf.start_delay(now - 100_000_000, now) == 0.0
    with pytest.raises(tf.TrajectoryError) as old:
        tf.start_delay(now - 2_000_000_000, now)
    assert old.value.code == tf.OLD_HEADER_TIMESTAMP and 'in the past' in str(old.value)


def test_tolerances_from_a_goal():
    tol = tf.Tolerances.from_goal(JOINT_NAMES, {'elbow_joint': 0.2, 'wrist_1_joint': -1.0},
                                  {'wrist_3_joint': 0.001}, 1.5)
    assert tol.path[2] == 0.2 and tol.path[3] == math.inf and tol.path[0] == tf.PATH_TOLERANCE
    assert tol.goal[5] == 0.001 and tol.goal[0] == tf.GOAL_TOLERANCE and tol.goal_time == 1.5
    with pytest.raises(tf.TrajectoryError) as unknown:
        tf.Tolerances.from_goal(JOINT_NAMES, {'bogus': 0.1})
    assert unknown.value.code == tf.INVALID_JOINTS


def test_a_delayed_start_holds_first(world):
    follower = tf.TrajectoryFollower(world, _to_target(1.0), delay=0.5)
    q0 = world.joint_state()[1]
    for _ in range(100):                                   # 0.42 s of the 0.5 s delay
        assert follower.step() is None
    assert np.abs(world.joint_state()[1] - q0).max() < 2e-3
    assert _follow(follower).ok
    assert follower.steps * TIME_STEP == pytest.approx(1.5, abs=0.1)


def test_an_unreachable_goal_tolerance_ends_goal_tolerance_violated(world):
    tol = tf.Tolerances.from_goal(JOINT_NAMES, goal={n: 1e-9 for n in JOINT_NAMES}, goal_time=0.2)
    outcome = _follow(tf.TrajectoryFollower(world, _to_target(1.0), tol))
    assert outcome.code == tf.GOAL_TOLERANCE_VIOLATED and 'from its goal' in outcome.reason


def _down_at(world, xy, above, depth, time_down=2.0):
    """A trajectory: tip above (x, y) at `above` m, then down to `depth` m (table z)."""
    q_above = world.arm.ik((*xy, above))
    q_down = world.arm.ik((*xy, depth))       # IK from HOME: the same branch as q_above
    return _trajectory([(3.0, q_above, []), (3.0 + time_down, q_down, [])])


def test_driving_the_tip_into_the_table_aborts(world):
    traj = _down_at(world, (0.2, 0.2), 0.1, -0.05)
    tol = tf.Tolerances.from_goal(JOINT_NAMES, {n: -1.0 for n in JOINT_NAMES})
    follower = tf.TrajectoryFollower(world, traj, tol)
    q_first = follower.trajectory.positions[0].copy()
    np.testing.assert_allclose(q_first, HOME, atol=1e-3)     # starts from the joints now
    outcome = _follow(follower)
    assert outcome.code == tf.PATH_TOLERANCE_VIOLATED and 'below the table' in outcome.reason
    assert world.arm.tip_position()[2] > -0.01                # stopped at once


def test_pressing_on_the_object_aborts(world):
    traj = _down_at(world, (0.0, 0.0), 0.12, 0.0)            # the box top is at 0.04 m
    tol = tf.Tolerances.from_goal(JOINT_NAMES, {n: -1.0 for n in JOINT_NAMES})
    outcome = _follow(tf.TrajectoryFollower(world, traj, tol))
    assert outcome.code == tf.PATH_TOLERANCE_VIOLATED and 'presses on the object' in outcome.reason


def test_run_stops_on_an_interrupt_and_holds(world):
    follower = tf.TrajectoryFollower(world, _to_target(2.0))
    calls = []

    def interrupt():
        calls.append(1)
        return tf.Outcome(tf.PATH_TOLERANCE_VIOLATED, 'stopped') if len(calls) > 200 else None

    progress = []
    outcome = follower.run(interrupt=interrupt, on_progress=progress.append, progress_period=0.0)
    assert outcome.reason == 'stopped' and follower.steps == 200 and len(progress) == 200
    held = world.joint_state()[1]
    world.settle()                                           # steps under hold_arm's command
    assert np.abs(world.joint_state()[1] - held).max() < 0.02
