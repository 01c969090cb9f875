# source env.sh: puts the project's venv, the built ros_ws and `ros2` on this shell's path.
# With a system ROS 2 Jazzy (/opt/ros/jazzy) it is sourced first and its real ros2cli is used.
_push_root=$(cd "$(dirname "${BASH_SOURCE[0]:-$0}")" && pwd)
if [ -f /opt/ros/jazzy/setup.bash ]; then
  # shellcheck disable=SC1091
  source /opt/ros/jazzy/setup.bash
fi
export VIRTUAL_ENV="$_push_root/.venv"
export PATH="$VIRTUAL_ENV/bin:$PATH"
if [ ! -f /opt/ros/jazzy/setup.bash ]; then
  # The ros-jazzy-* wheels install an ament prefix at the venv root.
  export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
  export CMAKE_PREFIX_PATH="$VIRTUAL_ENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
fi
export RMW_IMPLEMENTATION=${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}
if [ "${1:-}" != "--no-workspace" ] && [ -f "$_push_root/ros_ws/install/setup.bash" ]; then
  # shellcheck disable=SC1091
  source "$_push_root/ros_ws/install/setup.bash"
fi
unset _push_root
