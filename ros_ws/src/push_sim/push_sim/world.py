"""PushWorld: the table, one object, the pusher (on the UR10 or a gantry) and the camera.

Physics for quasi-static pushing (the object's motion is set by friction, not by inertia):
- Gravity 9.81 m/s^2 and the PyBullet time step of 1/240 s with 50 solver iterations (the
  defaults its contact solver is tuned for). At 0.05-0.1 m/s the pusher moves 0.2-0.4 mm per
  step, far below the 5 mm pusher radius, so contacts are resolved without tunnelling.
- Friction: Bullet multiplies the two bodies' coefficients, so the table has 1.0 and the object
  keeps the spec's value as its friction against the table. The pusher has 0.5, so pusher-object
  friction is 0.5 x the spec's. No restitution, no rolling or spinning friction: the support
  friction distribution comes from the multi-point contact of the flat bottom.
- The table is a plane: Bullet's convex-plane contact keeps up to four corners of the flat
  bottom in the manifold (a box table gives a single central point, on which objects spin).
- Cone friction (isotropic): with it a centred push turns a box by < 0.1 deg, against ~1 deg
  with Bullet's two-direction friction; the price is a creep of objects at rest of ~0.3 mrad/s
  in yaw (0.01 deg over a push), which the world never waits long enough to matter.
- Push speed 0.05 m/s on the arm and 0.1 m/s in fast mode; a settle phase after each push holds
  the pusher until the object is still (< 1 mm/s, < 0.6 deg/s), at most 0.25 s.
- Fast mode drives the same cylinder along the same path on an x-y gantry (two prismatic
  joints under POSITION_CONTROL at pushing height: no gravity along them); the arm mode plans
  the path with IK and follows it with the UR10's joint motors.

Poses are those of the object's own (polygon) frame: PyBullet puts a body's frame at its
centre of mass, so the body is created with its inertial frame at the PCOM and every pose is
converted back through that offset.
"""
from __future__ import annotations

import dataclasses
import hashlib
import pathlib
import tempfile
import time

import numpy as np
import pybullet as pb

from push_perception.contract import PUSH_WORKSPACE
from push_sim import shapes
from push_sim.arm import HOME, JOINT_NAMES, PUSHER_LENGTH, PUSHER_RADIUS, UR10
from push_sim.camera import Camera
from push_sim.objects import ObjectSpec, sample_pcom
from push_sim.scene_view import render_scene

TIME_STEP = 1.0 / 240.0
GRAVITY = 9.81
TABLE_FRICTION = 1.0
PUSHER_FRICTION = 0.5
PUSH_HEIGHT = 0.005               # pusher's lower end above the table during a push (m)
PUSH_SPEED = {'arm': 0.05, 'fast': 0.1}
MAX_PUSH_SPEED = 0.2              # m/s: above this pushes are no longer quasi-static
MIN_PUSH_SPEED = 0.005            # m/s: below this one push could tie the driver up for minutes
MOVE_SPEED = 0.1                  # arm: descent and lift speed of the tip (m/s)
JOINT_SPEED = 1.0                 # arm: joint speed of free moves (rad/s)
CLEARANCE = 0.06                  # arm: tip height above the object's top when moving over it
MIN_LENGTH = 0.001                # shorter segments are rejected as zero length (m)
MAX_TILT = np.deg2rad(15.0)       # an object tilted more has tipped over: pushes are refused
SETTLE_MAX_STEPS = 60
SETTLE_MIN_STEPS = 5
SETTLE_SPEED = 1e-3               # m/s
SETTLE_SPIN = 0.01                # rad/s
IK_TOLERANCE = 1e-3               # m: planned tip positions farther off count as unreachable
IK_SPACING = 0.005                # m between planned IK waypoints along straight moves
PARK = (1.5, 1.5)                 # fast mode: where the gantry pusher waits (out of view)
FAST_PUSHER_MASS = 0.5
ROBOT_BASE = (-0.70, 0.0, 0.0)


@dataclasses.dataclass
class PushOutcome:
    """Result of PushWorld.push. `executed` is false when nothing moved (a rejection)."""

    ok: bool
    reason: str
    pose_before: np.ndarray
    pose_after: np.ndarray
    contact_made: bool
    executed: bool = False


def _yaw(quat) -> float:
    return float(pb.getEulerFromQuaternion(quat)[2])


def _prism_obj(poly: np.ndarray, height: float) -> str:
    """Wavefront OBJ text of a convex CCW polygon extruded from z = 0 to z = height."""
    n = len(poly)
    lines = [f'v {x:.6f} {y:.6f} {z:.6f}' for z in (0.0, height) for x, y in poly]
    lines.append('f ' + ' '.join(str(i + 1) for i in reversed(range(n))))
    lines.append('f ' + ' '.join(str(n + i + 1) for i in range(n)))
    for i in range(n):
        j = (i + 1) % n
        lines.append(f'f {i + 1} {j + 1} {n + j + 1} {n + i + 1}')
    return '\n'.join(lines) + '\n'


class PushWorld:
    """One PyBullet world for pushing an object: the API of docs/ARCHITECTURE.md.

    mode: 'arm' (UR10 with joint control) or 'fast' (gantry pusher, same geometry and contacts).
    push_speed: default pusher speed along a segment (m/s); None = PUSH_SPEED[mode].
    real_time: sleep so that simulated time runs no faster than wall time.
    observer: called with no arguments about every `observe_period` simulated seconds while
    anything moves (e.g. to publish joint states); it may call this world's getters.
    """

    def __init__(self, mode: str = 'fast', push_speed: float | None = None,
                 real_time: bool = False, observer=None, observe_period: float = 0.02):
        if mode not in PUSH_SPEED:
            raise ValueError(f"mode must be 'arm' or 'fast', got {mode!r}")
        self.mode = mode
        self.push_speed = PUSH_SPEED[mode] if push_speed is None else float(push_speed)
        self.real_time = real_time
        self.observer = observer
        self._observe_every = max(1, round(observe_period / TIME_STEP))
        self._steps = 0
        self._tmp = tempfile.TemporaryDirectory(prefix='push_sim_')
        self.client = pb.connect(pb.DIRECT)
        self.camera = Camera()
        self._build()
        self.spec: ObjectSpec | None = None
        self._pcom_offset = np.zeros(2)
        self._inertial = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
        self._episode = 0

    # ---- construction -------------------------------------------------------------------
    def _build(self) -> None:
        """A fresh physics world: the table and the pusher (gantry or arm), no object. Every
        episode starts from one, so an episode's physics does not depend on the ones before it
        (the same trial gives the same pushes in any process, in any order)."""
        c = self.client
        pb.resetSimulation(physicsClientId=c)
        pb.setGravity(0, 0, -GRAVITY, physicsClientId=c)
        pb.setPhysicsEngineParameter(fixedTimeStep=TIME_STEP, numSolverIterations=50,
                                     enableConeFriction=1, physicsClientId=c)
        self.table = self._table()
        pb.changeDynamics(self.table, -1, lateralFriction=TABLE_FRICTION, restitution=0.0,
                          physicsClientId=c)
        self.arm = None
        if self.mode == 'arm':
            self.arm = UR10(c, ROBOT_BASE)
            self._pusher, self._pusher_link = self.arm.body, self.arm.pusher_link
        else:
            self._pusher, self._pusher_link = self._free_pusher(), 1   # the cylinder link
        pb.changeDynamics(self._pusher, self._pusher_link, lateralFriction=PUSHER_FRICTION,
                          physicsClientId=c)
        pb.setCollisionFilterPair(self._pusher, self.table, self._pusher_link, -1, 0,
                                  physicsClientId=c)
        self.body = None
        self._states: dict[int, int] = {}

    def _table(self) -> int:
        """The table top as a static plane at z = 0. A plane, not a box: Bullet's convex-plane
        contact keeps the flat bottom's corners in the manifold (a box gives one central point,
        on which objects spin), and it is transparent to the camera (its pixels would only be
        background, and skipping them makes rendering eight times faster)."""
        col = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=self.client)
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=(1.0, 1.0, 0.001),
                                   visualFramePosition=(0, 0, -0.001),
                                   rgbaColor=(0.6, 0.5, 0.4, 0.0), physicsClientId=self.client)
        return pb.createMultiBody(0.0, col, vis, (0, 0, 0), physicsClientId=self.client)

    def _free_pusher(self) -> int:
        """The arm-free pusher: the same cylinder on an x-y gantry (a fixed-base multibody
        with two prismatic joints at pushing height), so that its contacts are solved as
        the arm's are (a multibody link moved by motors; a free body driven by a constraint
        can spin about its axis and slides differently). Gravity acts along no joint."""
        c = self.client
        col = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=PUSHER_RADIUS,
                                      height=PUSHER_LENGTH, physicsClientId=c)
        vis = pb.createVisualShape(pb.GEOM_CYLINDER, radius=PUSHER_RADIUS,
                                   length=PUSHER_LENGTH, physicsClientId=c)
        z = PUSH_HEIGHT + PUSHER_LENGTH / 2
        return pb.createMultiBody(
            0.0, -1, -1, (0.0, 0.0, z),
            linkMasses=[FAST_PUSHER_MASS, FAST_PUSHER_MASS], linkCollisionShapeIndices=[-1, col],
            linkVisualShapeIndices=[-1, vis], linkPositions=[(0, 0, 0), (0, 0, 0)],
            linkOrientations=[(0, 0, 0, 1)] * 2, linkInertialFramePositions=[(0, 0, 0)] * 2,
            linkInertialFrameOrientations=[(0, 0, 0, 1)] * 2, linkParentIndices=[0, 1],
            linkJointTypes=[pb.JOINT_PRISMATIC] * 2, linkJointAxis=[(1, 0, 0), (0, 1, 0)],
            useMaximalCoordinates=False, physicsClientId=c)

    def _gantry(self, xy, velocity=(0.0, 0.0), teleport: bool = False) -> None:
        c = self.client
        if teleport:
            for j in (0, 1):
                pb.resetJointState(self._pusher, j, xy[j], 0.0, physicsClientId=c)
        pb.setJointMotorControlArray(self._pusher, [0, 1], pb.POSITION_CONTROL,
                                     targetPositions=list(map(float, xy)),
                                     targetVelocities=list(map(float, velocity)),
                                     forces=[500.0, 500.0], positionGains=[0.3, 0.3],
                                     velocityGains=[1.0, 1.0], physicsClientId=c)

    def _object_shapes(self, spec: ObjectSpec) -> tuple[int, int]:
        files = []
        for part in shapes.convex_decomposition(spec.footprint()):
            text = _prism_obj(part, spec.height)
            name = hashlib.sha1(text.encode()).hexdigest() + '.obj'
            path = pathlib.Path(self._tmp.name) / name
            path.write_text(text)
            files.append(str(path))
        n, c = len(files), self.client
        col = pb.createCollisionShapeArray([pb.GEOM_MESH] * n, fileNames=files,
                                           meshScales=[[1, 1, 1]] * n, physicsClientId=c)
        vis = pb.createVisualShapeArray([pb.GEOM_MESH] * n, fileNames=files,
                                        meshScales=[[1, 1, 1]] * n, physicsClientId=c)
        return col, vis

    def _inertia(self, spec: ObjectSpec, offset: np.ndarray) -> tuple[float, float, float]:
        """Diagonal inertia at the PCOM: the uniform prism's, moved there (parallel axes)."""
        poly = spec.footprint()
        area = abs(shapes.signed_area(poly))
        jx, jy, _ = shapes.second_moments(poly)
        m, h, d2 = spec.mass, spec.height, offset @ offset
        return (m * (jy / area + h * h / 12 + offset[1] ** 2),
                m * (jx / area + h * h / 12 + offset[0] ** 2),
                m * ((jx + jy) / area + d2))

    # ---- episode --------------------------------------------------------------------------
    def reset(self, spec: ObjectSpec, pose=(0.0, 0.0, 0.0), pcom_offset=None, rng=None) -> None:
        """Put `spec` on the table at `pose` (x, y, yaw of its own frame) and let it settle.

        pcom_offset: (dx, dy) of the PCOM from the centroid in the object frame; None takes
        the spec's, or a random one from `rng` (default seed 0) when the spec says 'random'.
        """
        c = self.client
        self._build()
        if pcom_offset is None:
            pcom_offset = spec.pcom_offset()
        if pcom_offset is None:
            pcom_offset = sample_pcom(spec, rng if rng is not None else np.random.default_rng(0))
        offset = np.asarray(pcom_offset, dtype=float).reshape(2)
        col, vis = self._object_shapes(spec)
        com = spec.centroid() + offset
        self._inertial = ((float(com[0]), float(com[1]), spec.height / 2), (0.0, 0.0, 0.0, 1.0))
        self.body = pb.createMultiBody(spec.mass, col, vis, (0, 0, 0),
                                       baseInertialFramePosition=self._inertial[0],
                                       physicsClientId=c)
        pb.changeDynamics(self.body, -1, lateralFriction=spec.friction, restitution=0.0,
                          rollingFriction=0.0, spinningFriction=0.0,
                          localInertiaDiagonal=self._inertia(spec, offset), physicsClientId=c)
        self.spec, self._pcom_offset = spec, offset
        self._episode += 1
        self._set_object_pose((pose[0], pose[1], pose[2]), z=0.001)
        if self.arm is not None:
            for j, q in zip(self.arm.joints, HOME):
                pb.resetJointState(self.arm.body, j, q, physicsClientId=c)
            self.arm.command(np.array(HOME))
        else:
            self._park_pusher()
        for _ in range(48):
            self._step()
        self._settle()

    def restore_pose(self, pose) -> None:
        """Put the object back on the table at `pose` (x, y, yaw), at rest."""
        self._require_object()
        self._set_object_pose(pose)

    def _set_object_pose(self, pose, z: float = 0.0) -> None:
        quat = pb.getQuaternionFromEuler((0, 0, pose[2]))
        pos, orn = pb.multiplyTransforms((pose[0], pose[1], z), quat, *self._inertial)
        pb.resetBasePositionAndOrientation(self.body, pos, orn, physicsClientId=self.client)
        pb.resetBaseVelocity(self.body, (0, 0, 0), (0, 0, 0), physicsClientId=self.client)

    def _require_object(self) -> None:
        if self.body is None:
            raise RuntimeError('no object: call reset() first')

    # ---- state ----------------------------------------------------------------------------
    def object_pose(self) -> np.ndarray:
        """(x, y, yaw) of the object's own frame in `table`."""
        self._require_object()
        com_pos, com_orn = pb.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        inv = pb.invertTransform(*self._inertial)
        pos, orn = pb.multiplyTransforms(com_pos, com_orn, *inv)
        return np.array([pos[0], pos[1], _yaw(orn)])

    def _to_table(self, local_xy: np.ndarray) -> np.ndarray:
        x, y, yaw = self.object_pose()
        c, s = np.cos(yaw), np.sin(yaw)
        return np.asarray(local_xy) @ np.array([[c, s], [-s, c]]) + (x, y)

    def centroid(self) -> np.ndarray:
        """Area centroid of the footprint in `table` (2,): the VCOM's ground truth."""
        self._require_object()
        return self._to_table(self.spec.centroid())

    def true_pcom(self) -> np.ndarray:
        """The physical centre of mass in `table` (2,)."""
        self._require_object()
        return self._to_table(self.spec.centroid() + self._pcom_offset)

    def pcom_offset(self) -> np.ndarray:
        """The PCOM offset from the centroid in the object frame (2,)."""
        return self._pcom_offset.copy()

    def footprint(self) -> np.ndarray:
        """The footprint polygon in `table` at the current pose (N, 2)."""
        self._require_object()
        return self._to_table(self.spec.footprint())

    def joint_state(self) -> tuple[list, np.ndarray, np.ndarray]:
        """(names, positions, velocities) of the UR10's six joints (fast mode: resting at home)."""
        if self.arm is None:
            return list(JOINT_NAMES), np.array(HOME), np.zeros(len(HOME))
        return self.arm.joint_state()

    def render_mask(self) -> np.ndarray:
        """(256, 256) uint8 mask, 255 on the object, from PyBullet's segmentation buffer."""
        self._require_object()
        return self.camera.render_mask(self.client, self.body)

    def render_scene(self) -> np.ndarray:
        """(240, 320, 3) uint8 RGB view of the scene from a 3/4 angle (scene_view.py), for people."""
        return render_scene(self.client, self.table, self.body)

    def camera_info(self) -> dict:
        """K (3x3), width, height, position (3,) and quaternion (xyzw) of camera_optical."""
        return self.camera.info()

    def save_state(self) -> int:
        """Snapshot the physics state (valid until the next reset); returns its id."""
        state = pb.saveState(physicsClientId=self.client)
        self._states[state] = self._episode
        return state

    def restore_state(self, state_id: int) -> None:
        """Return to a snapshot taken by save_state in the current episode."""
        if self._states.get(state_id) != self._episode:
            raise ValueError(f'state {state_id} is unknown or from an earlier episode')
        pb.restoreState(state_id, physicsClientId=self.client)
        if self.arm is not None:
            self.arm.command(self.arm.joint_positions())

    def discard_state(self, state_id: int) -> None:
        """Free a snapshot taken by save_state."""
        if self._states.pop(state_id, None) is not None:
            pb.removeState(state_id, physicsClientId=self.client)

    def close(self) -> None:
        """Disconnect from PyBullet and delete the generated meshes."""
        if self.client is not None:
            pb.disconnect(self.client)
            self.client = None
            self._tmp.cleanup()

    # ---- pushing --------------------------------------------------------------------------
    def check_push(self, start, end, speed: float | None = None) -> str:
        """Why the segment cannot be pushed ('' if it can), without moving anything."""
        start, end = np.asarray(start, dtype=float)[:2], np.asarray(end, dtype=float)[:2]
        if not (np.all(np.isfinite(start)) and np.all(np.isfinite(end))):
            return f'NaN or infinite coordinate in start {start.tolist()} or end {end.tolist()}'
        if speed is not None and not (np.isfinite(speed) and MIN_PUSH_SPEED <= speed <= MAX_PUSH_SPEED):
            return f'speed {speed} m/s outside [{MIN_PUSH_SPEED}, {MAX_PUSH_SPEED}] m/s'
        length = float(np.linalg.norm(end - start))
        if length < MIN_LENGTH:
            return f'zero length segment ({length * 1e3:.2f} mm < {MIN_LENGTH * 1e3:.0f} mm)'
        for name, p in (('start', start), ('end', end)):
            if np.any(np.abs(p) > PUSH_WORKSPACE):
                return (f'{name} ({p[0]:.3f}, {p[1]:.3f}) outside the workspace '
                        f'|x|, |y| <= {PUSH_WORKSPACE} m')
        if self.body is not None:
            tilt = self.tilt()
            if tilt > MAX_TILT:
                return (f'the object has tipped over ({np.degrees(tilt):.0f} deg from upright): it '
                        'is no longer a planar pushing problem')
            poly = self.footprint()
            gap = shapes.distance_to_boundary(poly, start)
            if shapes.contains(poly, start) or gap < PUSHER_RADIUS + 0.001:
                return (f'start point ({start[0]:.3f}, {start[1]:.3f}) inside the object '
                        f'(the pusher needs {(PUSHER_RADIUS + 0.001) * 1e3:.0f} mm clearance)')
        return ''

    def tilt(self) -> float:
        """Angle (rad) between the object's up axis and the table normal."""
        _, q = pb.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        up = np.asarray(pb.getMatrixFromQuaternion(q)).reshape(3, 3)[:, 2]
        return float(np.arccos(np.clip(up[2], -1.0, 1.0)))

    def push(self, start, end, speed: float | None = None) -> PushOutcome:
        """Push along the straight segment start -> end (table x, y) at `speed` m/s."""
        self._require_object()
        before = self.object_pose()
        reason = self.check_push(start, end, speed)
        if reason:
            return PushOutcome(False, reason, before, before.copy(), False)
        start, end = np.asarray(start, dtype=float)[:2], np.asarray(end, dtype=float)[:2]
        speed = self.push_speed if speed is None else float(speed)
        if self.arm is None:
            contact = self._push_free(start, end, speed)
        else:
            plan = self._plan_arm(start, end, speed)
            if isinstance(plan, str):
                return PushOutcome(False, plan, before, before.copy(), False)
            contact = self._run_arm(plan)
        return PushOutcome(True, '', before, self.object_pose(), contact, executed=True)

    def _step(self) -> None:
        pb.stepSimulation(physicsClientId=self.client)
        self._steps += 1
        if self.real_time:
            time.sleep(TIME_STEP)
        if self.observer is not None and self._steps % self._observe_every == 0:
            self.observer()

    def _touching(self) -> bool:
        return bool(pb.getContactPoints(self._pusher, self.body, physicsClientId=self.client))

    def _settle(self, contact: bool = False) -> bool:
        """Step until the object is still; returns whether the pusher touched it meanwhile."""
        for i in range(SETTLE_MAX_STEPS):
            self._step()
            contact = contact or self._touching()
            lin, ang = pb.getBaseVelocity(self.body, physicsClientId=self.client)
            if (i + 1 >= SETTLE_MIN_STEPS and np.linalg.norm(lin) < SETTLE_SPEED
                    and np.linalg.norm(ang) < SETTLE_SPIN):
                break
        return contact

    # fast mode
    def _park_pusher(self) -> None:
        """Teleports the pusher out of the way and lets collision detection see it there: Bullet
        keeps a pair's contact points until a collision pass finds the pair apart, so without it
        the next push's first step would still hold the contacts of the last push's end, seen from
        the new start (centimetres deep), and kick the object."""
        self._gantry(PARK[:2], teleport=True)
        pb.performCollisionDetection(physicsClientId=self.client)

    def _push_free(self, start, end, speed) -> bool:
        self._gantry(start, teleport=True)
        length = float(np.linalg.norm(end - start))
        n = max(1, int(np.ceil(length / (speed * TIME_STEP))))
        velocity = ((end - start) / (n * TIME_STEP)).tolist()
        path = (start + (end - start) * (np.arange(1, n + 1) / n)[:, None]).tolist()
        contact = False
        for target in path:        # the k-th target start + (end - start) * (k / n), as floats
            self._gantry(target, velocity)
            self._step()
            contact = contact or self._touching()
        self._gantry(end)
        contact = self._settle(contact)
        self._park_pusher()
        return contact

    # arm mode
    def _plan_arm(self, start, end, speed):
        """Joint waypoints [(q (6,), duration s, settle after)] for the whole push, or the
        reason it can't be done. IK runs on the arm's kinematic state, restored afterwards."""
        arm, c = self.arm, self.client
        above = PUSH_HEIGHT + max(0.12, self.spec.height + CLEARANCE)
        legs = [('free', (*start, above), None),
                ('line', (*start, PUSH_HEIGHT), MOVE_SPEED),
                ('push', (*end, PUSH_HEIGHT), speed),
                ('line', (*end, above), MOVE_SPEED)]
        saved = pb.saveState(physicsClientId=c)
        try:
            q = arm.joint_positions()
            tip = arm.tip_position()
            plan = []
            for kind, target, leg_speed in legs:
                target = np.asarray(target)
                if kind == 'free':
                    points, durations = [target], None
                else:
                    n = max(1, int(np.ceil(np.linalg.norm(target - tip) / IK_SPACING)))
                    points = [tip + (target - tip) * (k / n) for k in range(1, n + 1)]
                    durations = np.linalg.norm(target - tip) / leg_speed / n
                for p in points:
                    q_new = self._solve_ik(p)
                    if q_new is None:
                        return (f'unreachable: the arm cannot put the pusher at '
                                f'({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f})')
                    dt = durations if durations is not None else max(
                        0.3, float(np.max(np.abs(q_new - q))) / JOINT_SPEED)
                    plan.append((q_new, dt, False))
                    q = q_new
                tip = target
                if kind == 'push':
                    plan[-1] = (plan[-1][0], plan[-1][1], True)
            home = np.array(HOME)
            plan.append((home, max(0.3, float(np.max(np.abs(home - q))) / JOINT_SPEED), False))
            return plan
        finally:
            pb.restoreState(saved, physicsClientId=c)
            pb.removeState(saved, physicsClientId=c)

    def _solve_ik(self, tip_xyz):
        """IK from the (planning) joint state, applied to it; None if the tip misses."""
        arm = self.arm
        q = arm.ik(tip_xyz)
        if np.any(q < arm.lower) or np.any(q > arm.upper):
            return None
        for j, qj in zip(arm.joints, q):
            pb.resetJointState(arm.body, j, qj, physicsClientId=self.client)
        if np.linalg.norm(arm.tip_position() - tip_xyz) > IK_TOLERANCE:
            return None
        return q

    def _run_arm(self, plan) -> bool:
        """Follow the planned waypoints with the joint motors; True if the pusher touched."""
        arm = self.arm
        q_prev = arm.joint_positions()
        contact = False
        for q_next, duration, settle in plan:
            n = max(1, int(round(duration / TIME_STEP)))
            qdot = (q_next - q_prev) / (n * TIME_STEP)
            for k in range(1, n + 1):
                arm.command(q_prev + (q_next - q_prev) * (k / n), qdot)
                self._step()
                contact = contact or self._touching()
            arm.command(q_next)
            if settle:
                contact = self._settle(contact)
            q_prev = q_next
        for _ in range(SETTLE_MAX_STEPS):
            self._step()
            if np.max(np.abs(arm.joint_positions() - q_prev)) < 1e-3:
                break
        return contact

    # arm mode, under outside joint control (the sim's ur interface: trajectory_follower.py)
    def step_arm(self, q, qdot=None) -> None:
        """One physics step with the arm's motors commanded to positions q (and feed-forward
        velocities qdot), as `_run_arm` commands them."""
        self.arm.command(np.asarray(q, dtype=float),
                         None if qdot is None else np.asarray(qdot, dtype=float))
        self._step()

    def hold_arm(self, q=None) -> None:
        """Command the motors to hold q (default: where the joints are now), at rest."""
        self.arm.command(self.arm.joint_positions() if q is None else np.asarray(q, dtype=float))

    def settle(self) -> bool:
        """Step until the object is still (as after a push); True if the pusher touched it."""
        self._require_object()
        return self._settle()

    def arm_contacts(self) -> tuple[float, float, float]:
        """(normal force of the arm on the table (N; the pusher itself does not collide with the
        table), normal force of the arm on the object (N), height of the pusher tip above the
        table (m)), from the contacts of the last step."""
        c = self.client
        table = sum(p[9] for p in pb.getContactPoints(self.arm.body, self.table, physicsClientId=c))
        obj = (sum(p[9] for p in pb.getContactPoints(self.arm.body, self.body, physicsClientId=c))
               if self.body is not None else 0.0)
        return float(table), float(obj), float(self.arm.tip_position()[2])
