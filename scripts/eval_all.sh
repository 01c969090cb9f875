#!/usr/bin/env bash
# make eval: the paper's protocol (4 novel objects x TRIALS trials) for every method, both planners;
# the oracle-model methods on the first ORACLE_TRIALS trials of the same seeded sequence (paired);
# `full` and `paper` on the symmetric objects (scored modulo their symmetry); the check that the
# node graph and the in-process fast path agree; then docs/RESULTS.md; then its precision section
# (`make precision`, scripts/precision.sh: `full` at 1 cm / 3 deg on the same novel trials, the
# tipping check, the PCOM given; PRECISION=0 leaves it as it is).
# The oracle-model methods simulate 16 (paper) or 48 (full) pushes per stage-2 decision: the
# slowest part, paper-oracle-model most of it.
# The three parts run side by side so that the cores stay busy (the node-graph check mostly waits
# on messages); the novel-object run queues every method's trials through one pool of WORKERS
# processes, the slow oracle-model trials first so that the last ones to finish are short. The
# fast-path trials are bit-identical to those of a run on its own (each starts from a fresh world).
# DOMAIN_ID: the ROS domain of the node-graph check.
set -euo pipefail
TRIALS=${TRIALS:-100}
ORACLE_TRIALS=${ORACLE_TRIALS:-100}
WORKERS=${WORKERS:-$(nproc)}
SEED=${SEED:-0}
OUT=${OUT:-out/eval}
METHODS=paper-oracle-model,oracle-model,paper,full,paper-random,random,paper-no-ppe,no-ppe,paper-oracle-pcom,oracle-pcom
evaluate() {
  ros2 run push_planner evaluate --seed "$SEED" "$@"
}
background=()
stop_background() {   # on a failure or Ctrl-C: `ros2 run` hands the SIGINT to each evaluator
  if [ ${#background[@]} -gt 0 ]; then
    kill -INT "${background[@]}" 2>/dev/null || true
    wait
  fi
}
trap stop_background EXIT
evaluate --method full --compare-paths "${COMPARE:-40}" --domain-id "${DOMAIN_ID:-77}" \
  --out "$OUT/full" --quiet &
background+=($!)
evaluate --method full,paper --objects symmetric --trials "$TRIALS" --workers "$WORKERS" \
  --out "$OUT/symmetric" --quiet &
background+=($!)
evaluate --method "$METHODS" --trials "$TRIALS" --oracle-trials "$ORACLE_TRIALS" \
  --workers "$WORKERS" --out "$OUT"
for pid in "${background[@]}"; do
  wait "$pid"
done
background=()
python scripts/results_doc.py --eval-dir "$OUT"
if [ "${PRECISION:-1}" != 0 ]; then
  TRIALS="$TRIALS" SEED="$SEED" WORKERS="$WORKERS" bash scripts/precision.sh
fi
