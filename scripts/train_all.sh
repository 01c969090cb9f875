#!/usr/bin/env bash
# make models: data generation and training of every model, then the model card's metrics.
# SEQUENCES (default 57000, the paper's dataset size) and WORKERS set the data size and the
# parallelism; shards already on disk are kept (an interrupted run resumes). The training budgets
# below fit a 2-core CPU in under an hour (the three FDEs, one after the other, take most of it):
# the encoder sees a sample of the masks, the PPE and CAP a subset of the sequences (each model's
# .json records what it used). The FDE trains in
# the push frame for 120 epochs at Adam 3e-4 (the paper's 50 at 1e-4 had not converged);
# FDE_FRAME=table trains it in the table frame; models/paper_fde holds one trained as the paper
# does, models/shape_fde one that also reads 16 samples of the outline (tried, not adopted:
# docs/ARCHITECTURE.md). The PPE's spread head (its own uncertainty) learns afterwards on
# SPREAD_SEQUENCES sequences of their own seed, which the PPE has not seen.
set -euo pipefail
SEQUENCES=${SEQUENCES:-57000}
WORKERS=${WORKERS:-$(nproc)}
DATA=${DATA:-data}
MODELS=${MODELS:-models}
FDE_FRAME=${FDE_FRAME:-push}
SPREAD_SEQUENCES=${SPREAD_SEQUENCES:-8000}
log() { echo "[models] $(date +%T) $*"; }

log "data: $SEQUENCES training sequences, $SPREAD_SEQUENCES for the PPE's spread, 2000 held-out, 2000 on novel objects"
ros2 run push_sim datagen --sequences "$SEQUENCES" --workers "$WORKERS" --seed 0 --out "$DATA/train"
ros2 run push_sim datagen --sequences "$SPREAD_SEQUENCES" --workers "$WORKERS" --seed 3 --out "$DATA/spread"
ros2 run push_sim datagen --sequences 2000 --workers "$WORKERS" --seed 1 --out "$DATA/heldout"
ros2 run push_sim datagen --sequences 2000 --workers "$WORKERS" --seed 2 \
  --objects "$(python -c 'from push_sim.objects import library_path; print(library_path("novel"))')" \
  --out "$DATA/novel"

log "training: encoder and PPE in parallel, then CAP and FDE"
OMP_NUM_THREADS=1 ros2 run push_planner train_encoder --data-dir "$DATA/train" --out-dir "$MODELS" \
  --max-masks 40000 --epochs 5 &
encoder=$!
OMP_NUM_THREADS=1 ros2 run push_planner train_ppe --data-dir "$DATA/train" --out-dir "$MODELS" \
  --max-sequences 24000 --epochs 15 &
ppe=$!
wait "$encoder"
OMP_NUM_THREADS=1 ros2 run push_planner train_fde --data-dir "$DATA/train" --out-dir "$MODELS" \
  --frame "$FDE_FRAME" --epochs 120 --lr 3e-4
OMP_NUM_THREADS=1 ros2 run push_planner train_fde --data-dir "$DATA/train" --out-dir "$MODELS/paper_fde" \
  --frame table   # the paper's FDE (50 epochs, Adam 1e-4), for make ablations' `paper-fde`
OMP_NUM_THREADS=1 ros2 run push_planner train_fde --data-dir "$DATA/train" --out-dir "$MODELS/shape_fde" \
  --frame push --shape-samples 16 --epochs 120 --lr 3e-4   # bench_fde_shapes --models models/shape_fde
OMP_NUM_THREADS=1 ros2 run push_planner train_cap --data-dir "$DATA/train" --out-dir "$MODELS" \
  --encoder "$MODELS/encoder.pt" --max-sequences 30000
wait "$ppe"
OMP_NUM_THREADS=1 ros2 run push_planner train_ppe_spread --data-dir "$DATA/spread" --models-dir "$MODELS"

log "model card metrics"
ros2 run push_planner model_metrics --models-dir "$MODELS" --heldout "$DATA/heldout" --novel "$DATA/novel"
log "done"
