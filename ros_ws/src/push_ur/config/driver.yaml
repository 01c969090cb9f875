# Parameters of the push_ur `driver` node (push_ur.driver_node), a push driver on a UR arm under
# ur_robot_driver. Start with:
#   ros2 run push_ur driver --ros-args --params-file config/driver.yaml
# Lists of doubles must be written with decimal points ([-0.70, 0.0, 0.0]): rcl refuses mixed lists.
push_ur_driver:
  ros__parameters:   # plane_height and pusher_radius: from push_perception/config/contract.yaml
    controller: scaled_joint_trajectory_controller   # its /<controller>/follow_joint_trajectory takes the pushes; also joint_trajectory_controller, passthrough_trajectory_controller
    tf_prefix: ""              # prefix of the joint names in /joint_states and in the goals (the UR launch file's tf_prefix)
    ur_type: ur10              # kinematics (UR's nominal DH parameters): ur10 | ur10e (ur3, ur5, ur3e, ur5e, ur20 too)
    base_xyz: [-0.70, 0.0, 0.0]         # the controller's `base` frame in table (m)
    base_rpy: [0.0, 0.0, 3.141592653589793]   # its roll, pitch, yaw (rad): `base` is base_link turned by pi about z
    calibration: ""            # table calibration YAML; its robot_base {position, orientation} replaces base_xyz/base_rpy
    tool_length: 0.20          # tool0 to the pusher tip along tool0 z (m)
    parked_joints: [0.0, -2.3, 1.4, -0.671, -1.5708, 0.0]   # rad; where the arm waits after each push, out of the camera's view
    joint_speed: 1.0           # joint speed of the joint-space moves to the start and back to parked (rad/s)
    push_speed: 0.05           # pusher speed for a command's speed 0 (m/s)
    min_push_speed: 0.005      # slower commands are refused (m/s)
    max_push_speed: 0.2        # faster commands are refused (m/s)
    object_height: 0.10        # the tip clears this when it moves above the object (m), until /push/object_height (std_msgs/Float64) says otherwise
    queue_depth: 8             # commands that may wait for execution; a command finding it full is refused
    max_command_age: 10.0      # commands stamped longer ago are refused (s); 0 = no limit
    speed_scaling_timeout: 10.0   # a push held at speed scaling 0 (pause, protective stop) longer than this is cancelled, FAILED (s)
    server_timeout: 5.0        # wait this long for the action server, and for its answer to a goal request (s)
    result_margin: 5.0         # the controller's result may come this long after the trajectory's duration (scaled by the speed scaling); later: cancelled, FAILED (s)
    settle_time: 0.2           # mask_stamp = the first /push/mask stamped this long after the controller's answer (s)
    mask_timeout: 5.0          # wait this long for that mask; none: EXECUTED with mask_stamp 0 (s)
    dry_run: false             # true: plan, publish /push_ur/planned_trajectory and /push_ur/tip_path, answer REJECTED "dry run", move nothing (may be set at run time)
    reset_service: ""          # ResetEpisode service that /push_ur/reset forwards to (with the sim: /sim/reset); "" = none, the operator places the object
