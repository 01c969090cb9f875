#!/usr/bin/env bash
# make ablations: the full planner with each of its additions taken away or changed, on the
# validation shapes (objects/validation.yaml: shapes of our own, never the reported ones), 20
# trials per shape, seed 3, the same trials for every variant; then docs/ABLATIONS.md, each
# variant paired with `full` on those trials. This is where full's settings were chosen.
set -euo pipefail
TRIALS=${TRIALS:-20}
SEED=${SEED:-3}
WORKERS=${WORKERS:-$(nproc)}
OUT=${OUT:-out/ablations}
run() {   # run NAME METHOD [--set FIELD=VALUE ...]
  ros2 run push_planner evaluate --objects validation --trials "$TRIALS" --seed "$SEED" \
    --workers "$WORKERS" --quiet --method "$2" --out "$OUT/$1" "${@:3}"
}
run full full
run paper paper
run no-uniform-roots full --set lookahead_uniform_roots=0
run no-push-memory full --set push_memory=false
run no-pcom-fit full --set pcom_fit=false
run neither full --set lookahead_uniform_roots=0 --set push_memory=false
run memory-angle-20 full --set push_memory_angle_deg=20
run uniform-roots-200 full --set lookahead_uniform_roots=200
run wider-search full --set lookahead_beam=8 --set lookahead_branch=64
run depth-4 full --set lookahead_depth=4
run stage1-turn-choice full --set stage1_choice=turn --set stage1_lateral_lines=2 --set stage1_lateral_offset=0.005
run stage1-grazing-lines full --set stage1_min_incidence=0
run stage1-2-lines full --set stage1_lateral_lines=2
run stage1-6-lines full --set stage1_lateral_lines=6
run stage1-no-side-directions full --set stage1_side_directions=0
run stage1-side-30 full --set stage1_side_directions=1
run stage1-side-15x4 full --set stage1_side_directions_deg=15 --set stage1_side_directions=4
run stage1-lookahead full --set stage1_choice=lookahead
run stage1-no-lookahead-after full --set stage1_lookahead_after=0
run stage1-no-yaw-distance full --set stage1_yaw_distance=0
run stage1-yaw-distance-7cm full --set stage1_yaw_distance=0.07
run stage1-yaw-distance-15cm full --set stage1_yaw_distance=0.15
run stage1-handover-5cm full --set stage1_tolerance=0.05
run stage1-handover-12cm full --set stage1_tolerance=0.12
run stop-margin-1cm full --set stop_margin=0.01
run stop-margin-3deg full --set stop_margin_deg=3
run stop-margin-4deg full --set stop_margin_deg=4
run target-2cm full --set lookahead_target_position=0.02
run target-3.2cm full --set lookahead_target_position=0.032
run target-4deg full --set lookahead_target_orientation_deg=4
run target-7deg full --set lookahead_target_orientation_deg=7
run cost-rotation-6deg full --set lookahead_push_rotation_deg=6
run cost-rotation-11deg full --set lookahead_push_rotation_deg=11
# The FDE as the paper trains it (table frame, 50 epochs, Adam 1e-4; models/paper_fde) with the
# shipped CAP and PPE.
paper_fde_models="$OUT/paper-fde-models"
mkdir -p "$paper_fde_models"
cp models/cap.pt models/cap.json models/ppe.pt models/ppe.json models/paper_fde/fde.pt \
  models/paper_fde/fde.json "$paper_fde_models/"
run paper-fde full --models-dir "$paper_fde_models"
# The simulator's true change of each of stage 1's lines in place of the FDE's (stage 2 as in
# full): what stage 1's choice loses to the FDE's error.
run oracle-stage1 oracle-stage1
python scripts/ablation_doc.py --dir "$OUT" --out docs/ABLATIONS.md
