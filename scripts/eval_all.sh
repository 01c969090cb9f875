#!/usr/bin/env bash
# make eval: the paper's protocol (4 novel objects x TRIALS trials) for every method, the check
# that the node graph and the in-process fast path agree, and docs/RESULTS.md.
# oracle-model simulates ORACLE_CANDIDATES pushes per stage-2 decision and is ~5x slower, so it
# runs ORACLE_TRIALS trials per object (the first ones of the same seeded sequence).
set -euo pipefail
TRIALS=${TRIALS:-100}
ORACLE_TRIALS=${ORACLE_TRIALS:-25}
WORKERS=${WORKERS:-$(nproc)}
SEED=${SEED:-0}
OUT=${OUT:-out/eval}
for method in full random no-ppe oracle-pcom; do
  ros2 run push_planner evaluate --method "$method" --trials "$TRIALS" --workers "$WORKERS" \
    --seed "$SEED" --out "$OUT/$method"
done
ros2 run push_planner evaluate --method oracle-model --trials "$ORACLE_TRIALS" --workers "$WORKERS" \
  --seed "$SEED" --out "$OUT/oracle-model"
ros2 run push_planner evaluate --method full --compare-paths "${COMPARE:-40}" --seed "$SEED" \
  --out "$OUT/full"
python scripts/results_doc.py --eval-dir "$OUT"
