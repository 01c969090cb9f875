cmake_minimum_required(VERSION 3.8)
project(push_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(action_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/PushCommand.msg"
  "msg/PushResult.msg"
  "msg/ObjectState.msg"
  "msg/PlannerStatus.msg"
  "srv/ResetEpisode.srv"
  "srv/GetGroundTruth.srv"
  "srv/SetSpeedScaling.srv"
  "action/PushToPose.action"
  DEPENDENCIES std_msgs geometry_msgs builtin_interfaces action_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
