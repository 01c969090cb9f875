<?xml version="1.0"?>
<package format="3">
  <name>control_msgs</name>
  <version>5.8.0</version>
  <description>The FollowJointTrajectory action of control_msgs (Jazzy release 5.x) and the messages it uses, type for type identical to the release, for installs that lack the real package. Built only where the system has no control_msgs.</description>
  <maintainer email="dev@push.local">push dev</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>action_msgs</depend>
  <depend>builtin_interfaces</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>trajectory_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
