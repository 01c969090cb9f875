#!/usr/bin/env bash
# make eval: the paper's protocol (4 novel objects x TRIALS trials) for every method, both planners;
# the oracle-model methods on the first ORACLE_TRIALS trials of the same seeded sequence (paired);
# `full` and `paper` on the symmetric objects (scored modulo their symmetry); the check that the
# node graph and the in-process fast path agree; then docs/RESULTS.md.
# oracle-model simulates ORACLE_CANDIDATES pushes per stage-2 decision and is ~5x slower.
set -euo pipefail
TRIALS=${TRIALS:-100}
ORACLE_TRIALS=${ORACLE_TRIALS:-25}
WORKERS=${WORKERS:-$(nproc)}
SEED=${SEED:-0}
OUT=${OUT:-out/eval}
run() {   # run METHOD TRIALS OUT_DIR [more evaluate arguments]
  ros2 run push_planner evaluate --method "$1" --trials "$2" --workers "$WORKERS" --seed "$SEED" \
    --out "$3" "${@:4}"
}
for method in paper full paper-random random paper-no-ppe no-ppe paper-oracle-pcom oracle-pcom; do
  run "$method" "$TRIALS" "$OUT/$method"
done
for method in paper-oracle-model oracle-model; do
  run "$method" "$ORACLE_TRIALS" "$OUT/$method"
done
for method in full paper; do
  run "$method" "$TRIALS" "$OUT/symmetric/$method" --objects symmetric
done
ros2 run push_planner evaluate --method full --compare-paths "${COMPARE:-40}" --seed "$SEED" \
  --out "$OUT/full"
python scripts/results_doc.py --eval-dir "$OUT"
