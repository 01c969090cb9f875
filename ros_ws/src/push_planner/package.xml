<?xml version="1.0"?>
<package format="3">
  <name>push_planner</name>
  <version>0.1.0</version>
  <description>Learned models of the hybrid 2-stage pushing method (CAP, FDE, PPE), their training and evaluation, and the planner and PPE nodes.</description>
  <maintainer email="dev@push.local">push dev</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>push_msgs</exec_depend>
  <exec_depend>push_perception</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-torch</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- torch comes from pip (requirements.txt); rosdep has no key for it. -->

  <!-- push_sim is optional at run time: the nodes (planner, ppe) import none of it (.importlinter's
       deployment contract), so a robot needs no simulator. The research tools (evaluate, the
       benches, the demo) and bringup with its default simulator (a robot's bringup passes the
       no-sim flag) import or start it: install push_sim for those. -->
  <test_depend>push_sim</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
