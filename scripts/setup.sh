#!/usr/bin/env bash
# make setup: a Python 3.11 venv at .venv with the pinned requirements, the fix of the ROS 2
# wheels' CMake export paths, the ros2 stand-in (only without a real ros2cli), and a colcon
# build of ros_ws. Idempotent: each step is skipped when its inputs did not change.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
venv=$root/.venv
stamp=$venv/.stamps
py=${PYTHON:-python3.11}
log() { echo "[setup] $*"; }

system_ros=""
if [ -f /opt/ros/jazzy/setup.bash ]; then
  system_ros=/opt/ros/jazzy
  log "found a system ROS 2 Jazzy at $system_ros: using it instead of the ros-jazzy-* wheels"
fi

if [ ! -x "$venv/bin/python" ]; then
  log "creating $venv with $py"
  if [ -n "$system_ros" ]; then "$py" -m venv --system-site-packages "$venv"; else "$py" -m venv "$venv"; fi
fi
mkdir -p "$stamp"

reqs=(requirements.txt)
[ -z "$system_ros" ] && reqs+=(requirements-ros.txt)
req_hash=$(cat "${reqs[@]}" | sha256sum | cut -c1-16)
if [ "$(cat "$stamp/requirements" 2>/dev/null)" != "$req_hash" ]; then
  log "installing ${reqs[*]}"
  args=(); for r in "${reqs[@]}"; do args+=(-r "$r"); done
  "$venv/bin/pip" install -q --disable-pip-version-check "${args[@]}" 2> >(grep -v "is ignored: it is neither" >&2)
  echo "$req_hash" > "$stamp/requirements"
else
  log "requirements unchanged"
fi

if [ -z "$system_ros" ]; then
  # The wheels' CMake exports name the build machine's Python; point them at ours.
  py_inc=$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')
  np_inc=$("$venv/bin/python" -c 'import numpy; print(numpy.get_include())')
  files=$(grep -l "/opt/python/cp311-cp311" "$venv"/share/*/cmake/*.cmake 2>/dev/null || true)
  if [ -n "$files" ]; then
    log "rewriting build-machine Python paths in $(echo "$files" | wc -l) CMake export files"
    # shellcheck disable=SC2086
    sed -i -e "s#/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include#$np_inc#g" \
           -e "s#/opt/python/cp311-cp311/include/python3.11#$py_inc#g" $files
  fi
  # The ros2 stand-in, only where no real ros2cli is installed.
  if ! "$venv/bin/python" -c 'import ros2cli' 2>/dev/null; then
    printf '#!/bin/sh\nexec "%s/bin/python" "%s/tools/ros2_standin/ros2" "$@"\n' "$venv" "$root" > "$venv/bin/ros2"; chmod 755 "$venv/bin/ros2"
  fi
fi

# colcon build, skipped when no source file changed since the last build.
# Tests are run from the source tree, so a change of a package's test/ alone rebuilds nothing.
src_hash=$(find ros_ws/src -type f -not -name '*.pyc' -not -path '*/__pycache__/*' -not -path 'ros_ws/src/*/test/*' -print0 | sort -z |
           xargs -0 sha256sum | sha256sum | cut -c1-16)
if [ "$(cat "$stamp/colcon" 2>/dev/null)" != "$src_hash" ] || [ ! -f ros_ws/install/setup.bash ]; then
  log "colcon build of ros_ws"
  # shellcheck disable=SC1091
  source "$root/env.sh" --no-workspace
  # control_msgs is ours only where the system has none (the wheels lack it; a full ROS install has it).
  skip=()
  if [ -n "$system_ros" ] && [ -f "$system_ros/share/control_msgs/package.xml" ]; then
    skip=(--packages-skip control_msgs)
    log "using the system's control_msgs"
  fi
  (cd ros_ws && colcon build --symlink-install --event-handlers console_cohesion- "${skip[@]}" \
     --cmake-args -DPython3_EXECUTABLE="$venv/bin/python" -DBUILD_TESTING=OFF > build.log 2>&1) ||
    { tail -40 ros_ws/build.log; log "colcon build failed (full log: ros_ws/build.log)"; exit 1; }
  echo "$src_hash" > "$stamp/colcon"
else
  log "workspace unchanged"
fi

# The nodes' numba kernels, compiled into numba's cache now rather than by the first nodes that
# start (tens of seconds on a loaded machine; seconds when cached).
log "numba kernels"
# shellcheck disable=SC1091
(set +u; source "$root/env.sh" >/dev/null && python -c \
  'import push_ur.kinematics as k, push_perception.contact_kernels as c; k.warm(); c.warm()') ||
  { log "compiling the numba kernels failed"; exit 1; }
# The project's bytecode, compiled once now rather than by each of the test workers and node
# processes that first import a module at the same time (run_tests.sh keeps it cached).
log "bytecode"
"$venv/bin/python" -m compileall -q -j 0 ros_ws/src ros_ws/install tests tools scripts > /dev/null ||
  { log "compiling the bytecode failed"; exit 1; }
log "done: 'source env.sh' to use it"
