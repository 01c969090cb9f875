"""The UR10 of example-robot-data with the pusher cylinder on its flange, moved by joint motors.

The URDF is the package's `ur10_robot.urdf`, found at run time through the installed
`example-robot-data` distribution; its `package://example-robot-data/...` mesh paths
are rewritten to absolute paths below that distribution's `share` folder (PyBullet looks for
`package://` meshes only around the URDF file, and ours is a generated copy). Two links are
appended: `pusher` (a cylinder of radius 5 mm and length 20 cm along tool0's z axis, rigidly
fixed to tool0) and `pusher_tip` (a frame at the cylinder's lower end), which is the IK target.

Joint targets come from `calculateInverseKinematics`; they are reached by POSITION_CONTROL
motors. The arm is teleported only to its home pose when it is loaded.
"""
import functools
import importlib.metadata
import pathlib
import tempfile

import numpy as np
import pybullet as pb

from push_perception.contract import PUSHER_RADIUS

JOINT_NAMES = ('shoulder_pan_joint', 'shoulder_lift_joint', 'elbow_joint',
               'wrist_1_joint', 'wrist_2_joint', 'wrist_3_joint')
PUSHER_LENGTH = 0.20
PUSHER_MASS = 0.1
# Folded over the base, upper arm up and forearm back: the whole arm lies outside the camera's
# view (|x|, |y| < 0.38 m on the table) while the base stays at x = -0.70 m.
HOME = (0.0, -2.3, 1.4, -0.671, -1.5708, 0.0)
TIP_DOWN_XYZW = (1.0, 0.0, 0.0, 0.0)      # tool z axis pointing down (-z of the table)
MOTOR_FORCES = (330.0, 330.0, 150.0, 54.0, 54.0, 54.0)   # URDF effort limits (N m)

_PUSHER_LINKS = f"""
  <link name="pusher">
    <visual><origin xyz="0 0 {PUSHER_LENGTH / 2}"/>
      <geometry><cylinder radius="{PUSHER_RADIUS}" length="{PUSHER_LENGTH}"/></geometry></visual>
    <collision><origin xyz="0 0 {PUSHER_LENGTH / 2}"/>
      <geometry><cylinder radius="{PUSHER_RADIUS}" length="{PUSHER_LENGTH}"/></geometry>
    </collision>
    <inertial><origin xyz="0 0 {PUSHER_LENGTH / 2}"/><mass value="{PUSHER_MASS}"/>
      <inertia ixx="3e-4" iyy="3e-4" izz="2e-6" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="pusher_joint" type="fixed">
    <parent link="tool0"/><child link="pusher"/><origin xyz="0 0 0"/>
  </joint>
  <link name="pusher_tip">
    <inertial><mass value="0.001"/>
      <inertia ixx="1e-9" iyy="1e-9" izz="1e-9" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="pusher_tip_joint" type="fixed">
    <parent link="pusher"/><child link="pusher_tip"/><origin xyz="0 0 {PUSHER_LENGTH}"/>
  </joint>
</robot>"""


@functools.cache
def robot_data_share() -> pathlib.Path:
    """The `share` folder of the installed example-robot-data (holds example-robot-data/)."""
    dist = importlib.metadata.distribution('example-robot-data')
    for f in dist.files or ():
        if f.as_posix().endswith('share/example-robot-data/package.xml'):
            return pathlib.Path(dist.locate_file(f)).resolve().parents[1]
    raise FileNotFoundError('example-robot-data is installed without share/example-robot-data')


def ur10_urdf_path() -> pathlib.Path:
    """The UR10 URDF of example-robot-data."""
    return robot_data_share() / 'example-robot-data/robots/ur_description/urdf/ur10_robot.urdf'


def _urdf_with_pusher(directory: pathlib.Path) -> pathlib.Path:
    share = robot_data_share().as_posix()
    text = ur10_urdf_path().read_text().replace('package://', share + '/')
    path = directory / 'ur10_pusher.urdf'
    path.write_text(text[:text.rindex('</robot>')] + _PUSHER_LINKS)
    return path


class UR10:
    """The arm in one PyBullet client: loading, IK, motor commands and joint readings."""

    def __init__(self, client: int, base_position=(-0.70, 0.0, 0.0)):
        self._client = client
        with tempfile.TemporaryDirectory() as tmp:
            # Implicit cylinder: the same exact shape as fast mode's pusher, not a hull of it.
            flags = pb.URDF_USE_INERTIA_FROM_FILE | pb.URDF_USE_IMPLICIT_CYLINDER
            self.body = pb.loadURDF(str(_urdf_with_pusher(pathlib.Path(tmp))), base_position,
                                    useFixedBase=True, flags=flags, physicsClientId=client)
        names = {pb.getJointInfo(self.body, j, physicsClientId=client)[1].decode(): j
                 for j in range(pb.getNumJoints(self.body, physicsClientId=client))}
        self.joints = [names[n] for n in JOINT_NAMES]
        self.pusher_link = names['pusher_joint']
        self.tip_link = names['pusher_tip_joint']
        info = [pb.getJointInfo(self.body, j, physicsClientId=client) for j in self.joints]
        self.lower = np.array([i[8] for i in info])
        self.upper = np.array([i[9] for i in info])
        self.max_velocity = np.array([i[11] for i in info])
        for j, q in zip(self.joints, HOME):
            pb.resetJointState(self.body, j, q, physicsClientId=client)
        self.command(np.array(HOME))

    def joint_positions(self) -> np.ndarray:
        """Measured joint angles (6,) in rad."""
        return np.array([s[0] for s in pb.getJointStates(self.body, self.joints,
                                                         physicsClientId=self._client)])

    def joint_state(self) -> tuple[list, np.ndarray, np.ndarray]:
        """(names, positions (6,), velocities (6,)) as a driver reports them."""
        states = pb.getJointStates(self.body, self.joints, physicsClientId=self._client)
        return (list(JOINT_NAMES), np.array([s[0] for s in states]),
                np.array([s[1] for s in states]))

    def tip_position(self) -> np.ndarray:
        """World position (3,) of the pusher's lower end."""
        return np.array(pb.getLinkState(self.body, self.tip_link, computeForwardKinematics=True,
                                        physicsClientId=self._client)[4])

    def ik(self, tip_xyz) -> np.ndarray:
        """Joint angles (6,) that put the pusher tip at `tip_xyz` pointing down, found by
        PyBullet's damped least squares iterated from the body's current joint state (its
        null-space and `currentPositions` variants miss by millimetres here)."""
        q = pb.calculateInverseKinematics(
            self.body, self.tip_link, list(map(float, tip_xyz)), TIP_DOWN_XYZW,
            maxNumIterations=200, residualThreshold=1e-7, physicsClientId=self._client)
        return np.asarray(q[:6])

    def command(self, q: np.ndarray, qdot: np.ndarray | None = None) -> None:
        """Send joint position targets (and feed-forward velocities) to the motors."""
        qdot = np.zeros(6) if qdot is None else qdot
        pb.setJointMotorControlArray(
            self.body, self.joints, pb.POSITION_CONTROL, targetPositions=q.tolist(),
            targetVelocities=qdot.tolist(), forces=MOTOR_FORCES,
            positionGains=[0.3] * 6, velocityGains=[1.0] * 6, physicsClientId=self._client)
