"""The control_msgs in use is the Jazzy release's type: the same REP 2011 type hash and fields.

Where the system has no control_msgs (the PyPI wheels), the project builds its own interface
package (ros_ws/src/control_msgs); a real ur_robot_driver only accepts its goals if the DDS type
is identical to the release's, and Jazzy compares types by this hash. On a full ROS install the
system's package is used and must pass the same checks.
"""
import json
import pathlib

import pytest

# control_msgs 5.8.0 (jazzy), built from the release's own files with rosidl 4.6.
RELEASE_HASH = 'RIHS01_738ebcb7a2d7cfa42f9f1001cc99ce3a4383d1cfe508015d9be8485e4b1c66f6'
ACTION = 'control_msgs/action/FollowJointTrajectory'


def _description() -> dict:
    from ament_index_python.packages import get_package_share_directory
    path = pathlib.Path(get_package_share_directory('control_msgs'),
                        'action', 'FollowJointTrajectory.json')
    return json.loads(path.read_text())


def test_follow_joint_trajectory_has_the_release_type_hash():
    hashes = {h['type_name']: h['hash_string'] for h in _description()['type_hashes']}
    assert hashes[ACTION] == RELEASE_HASH


@pytest.mark.parametrize('type_name, fields', [
    ('FollowJointTrajectory_Goal', ['trajectory', 'multi_dof_trajectory', 'path_tolerance',
                                    'component_path_tolerance', 'goal_tolerance',
                                    'component_goal_tolerance', 'goal_time_tolerance']),
    ('FollowJointTrajectory_Result', ['error_code', 'error_string']),
    ('FollowJointTrajectory_Feedback', ['header', 'joint_names', 'desired', 'actual', 'error',
                                        'multi_dof_joint_names', 'multi_dof_desired',
                                        'multi_dof_actual', 'multi_dof_error']),
])
def test_fields_in_the_release_order(type_name, fields):
    from control_msgs.action import FollowJointTrajectory
    cls = getattr(FollowJointTrajectory, type_name.split('_')[1])
    assert list(cls.get_fields_and_field_types()) == fields


def test_result_constants_and_tolerance_messages():
    from control_msgs.action import FollowJointTrajectory
    from control_msgs.msg import JointComponentTolerance, JointTolerance
    r = FollowJointTrajectory.Result
    assert (r.SUCCESSFUL, r.INVALID_GOAL, r.INVALID_JOINTS, r.OLD_HEADER_TIMESTAMP,
            r.PATH_TOLERANCE_VIOLATED, r.GOAL_TOLERANCE_VIOLATED) == (0, -1, -2, -3, -4, -5)
    assert list(JointTolerance.get_fields_and_field_types()) == [
        'name', 'position', 'velocity', 'acceleration']
    c = JointComponentTolerance
    assert (c.X_AXIS, c.Y_AXIS, c.Z_AXIS, c.TRANSLATION, c.ROTATION) == (1, 2, 3, 4, 5)
    assert list(c.get_fields_and_field_types()) == [
        'joint_name', 'component', 'position', 'velocity', 'acceleration']
