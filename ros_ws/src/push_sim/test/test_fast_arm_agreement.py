"""Fast mode (pusher on a gantry) and arm mode (UR10 under joint control) move objects alike.

Each push of a sequence starts both modes from the same object pose (the fast one's previous
result), so differences do not compound. Tolerances on the pose after a push: 5 mm and 6 deg
for every push, 2 mm and 2.5 deg on average. For scale: fast mode itself moves an object up to
3 mm / 3.5 deg differently when the segment is shifted by 0.2 mm (pushes near a corner are that
sensitive). Measured here (11 pushes with contact, default speeds 0.1 and 0.05 m/s): at most
2.8 mm / 3.8 deg, on average 1.2 mm / 1.0 deg.
"""
import numpy as np
import pytest

from push_sim import objects
from push_sim.world import PushWorld

PUSHES = [((-0.09, 0.005), (-0.03, 0.005)),     # along x, nearly through the centre
          ((0.03, -0.09), (0.03, -0.03)),       # off-centre: translates and turns
          ((0.12, 0.0), (0.06, 0.02)),          # back along -x, slanted
          ((-0.02, 0.11), (-0.03, 0.05))]       # from +y
CASES = [('box_long', (0.0, 0.0, 0.3), (0.02, 0.0)), ('l_block', (-0.03, -0.03, 0.3), (0.0, 0.0)),
         ('disk', (0.0, 0.0, 0.0), (-0.01, 0.01)), ('cross', (0.0, 0.0, 0.3), (0.01, 0.01))]


@pytest.fixture(scope='module')
def worlds():
    fast, arm = PushWorld('fast'), PushWorld('arm')
    yield fast, arm
    fast.close()
    arm.close()


def test_same_motion_in_both_modes(worlds):
    library = {s.name: s for s in objects.load_objects(objects.library_path('train'))}
    errors = []
    for name, pose, offset in CASES:
        for w in worlds:
            w.reset(library[name], pose, pcom_offset=offset)
        for start, end in PUSHES:
            fast, arm = (w.push(start, end) for w in worlds)
            assert fast.ok and arm.ok, (fast.reason, arm.reason)
            assert fast.contact_made == arm.contact_made, (name, start)
            if fast.contact_made:
                d = fast.pose_after - arm.pose_after
                errors.append((np.hypot(d[0], d[1]), abs(np.angle(np.exp(1j * d[2])))))
            for w in worlds:
                w.restore_pose(fast.pose_after)
    errors = np.array(errors)
    assert len(errors) >= 10
    assert errors[:, 0].max() < 0.005 and np.degrees(errors[:, 1].max()) < 6.0, errors
    assert errors[:, 0].mean() < 0.002 and np.degrees(errors[:, 1].mean()) < 2.5, errors
