#!/usr/bin/env bash
# make precision: docs/RESULTS.md's section "Precise placement and tip-overs" without a full
# `make eval`: `full` on the novel library at the paper's goal region (5 cm, 10 deg) and at 1 cm /
# 3 deg on the same seeded trials, the novel library at 5 cm / 10 deg without the objects' heights
# (`--no-tipping`), the tall shapes (push_sim/objects/tall.yaml) with and without them and with a
# tipping check safe for every PCOM within 1 cm of the estimate (`tall-cautious`), and the
# novel objects with their PCOMs placed far from the centroid (scripts/far_pcom_objects.py) at
# 1 cm / 3 deg planned with the PPE's PCOM, the VCOM and the true PCOM; then
# scripts/precision_doc.py splices the section into docs/RESULTS.md. About 25 min on 2 cores.
set -euo pipefail
TRIALS=${TRIALS:-100}
SEED=${SEED:-0}
WORKERS=${WORKERS:-$(nproc)}
OUT=${OUT:-out/precision}
FAR_TRIALS=${FAR_TRIALS:-15}
TALL=ros_ws/src/push_sim/objects/tall.yaml
evaluate() {
  ros2 run push_planner evaluate --method full --trials "$TRIALS" --seed "$SEED" --workers "$WORKERS" --quiet "$@"
}
evaluate --out "$OUT/region-5cm"
evaluate --position-tolerance 0.01 --orientation-tolerance 3 --out "$OUT/region-1cm"
evaluate --no-tipping --out "$OUT/novel-no-heights"
evaluate --objects "$TALL" --out "$OUT/tall-heights"
evaluate --objects "$TALL" --no-tipping --out "$OUT/tall-no-heights"
evaluate --objects "$TALL" --set tip_pcom_radius=0.01 --out "$OUT/tall-cautious"
mkdir -p "$OUT"
python scripts/far_pcom_objects.py --objects novel --out "$OUT/far_novel.yaml"
for pcom in ppe:full vcom:no-ppe true:oracle-pcom; do
  evaluate --objects "$OUT/far_novel.yaml" --trials "$FAR_TRIALS" --method "${pcom#*:}" \
    --position-tolerance 0.01 --orientation-tolerance 3 --out "$OUT/far-1cm-${pcom%%:*}"
done
python scripts/precision_doc.py --dir "$OUT"
