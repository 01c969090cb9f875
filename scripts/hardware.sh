#!/usr/bin/env bash
# make hardware: the real-robot stack measured on the sim playing the hardware (docs/RESULTS.md,
# "The hardware stack"): the table calibration over camera seeds, rgbd_mask's masks against the
# exact ones, and the same TRIALS trials per novel object through the fast path, the node graph
# with the sim executing its own pushes (arm mode), push_ur on the sim as ur_robot_driver, and
# push_ur + rgbd_mask on the sim as UR and RealSense; then the section of docs/RESULTS.md.
# The three node-graph runs go side by side on their own ROS domains (they mostly wait).
set -euo pipefail
TRIALS=${TRIALS:-10}
SEED=${SEED:-0}
OUT=${OUT:-out/hardware}
mkdir -p "$OUT"
python scripts/calibration_check.py --out "$OUT/calibration.json"
python scripts/rgbd_mask_check.py --out "$OUT/rgbd_mask.json"
evaluate() {
  ros2 run push_planner evaluate --objects novel --method full --trials "$TRIALS" --seed "$SEED" --quiet "$@"
}
background=()
stop_background() {
  if [ ${#background[@]} -gt 0 ]; then
    kill -INT "${background[@]}" 2>/dev/null || true
    wait
  fi
}
trap stop_background EXIT
evaluate --via-ros --sim-mode arm --domain-id 191 --out "$OUT/ros-arm" &
background+=($!)
evaluate --via-ros --robot ur --domain-id 192 --out "$OUT/ros-ur" &
background+=($!)
evaluate --via-ros --robot ur --camera rgbd --domain-id 193 --out "$OUT/ros-ur-rgbd" &
background+=($!)
evaluate --workers 1 --out "$OUT/fast"
for pid in "${background[@]}"; do
  wait "$pid"
done
background=()
python scripts/hardware_doc.py --dir "$OUT"
