#!/usr/bin/env bash
# Memo section 7's proposals beside the memo's own scheme on the same tasks (docs/beyond.md), as figure-shaped
# CSVs in OUT_DIR: each task runs in process as the memo has it and with the proposal (configs/beyond/; the
# tables in OUT_DIR/runs/beyond/{memo,beyond}/TASK), then tools/beyond_figures.py writes beyond_TASK.csv
# (configs/figures/beyond.json plots them).
#   the matrix gain (lambda as a matrix):     the memo's config          configs/beyond/matrix_gain_TASK.yaml
#     planar_line, puma_finger_threshold, g1_thumb_line (configs/real/)
#   the wrist in the hand:   configs/beyond/wrist_in_hand_TASK.yaml with the memo's split (the whole arm, the
#     finger as the hand, eq. 11's scalar gain, eqs. 18-19 as written)      configs/beyond/wrist_in_hand_TASK.yaml
#     puma_small, puma_long, ur5_allegro
#   the dynamic rule: configs/beyond/dynamic_rule_puma_fast.yaml with both fractions 0 (the memo's static rule),
#     and as it is; on the ODE plant and the kinematic one      dynamic_rule_puma_{ode,kinematic}
#     configs/beyond/dynamic_rule_ur5_allegro_fast.yaml likewise (ODE plant)          dynamic_rule_ur5_allegro
#   the stack of tasks: configs/beyond/stack_whole_hand.yaml without its stack (the memo's scheme alone) and as it is
#     stack_whole_hand; configs/beyond/stack_ur5_allegro.yaml alone (its figure.csv as beyond_stack_ur5_allegro.csv)
# Usage: tools/beyond_figures.sh BIN_DIR OUT_DIR    (after tools/setup.sh: the real robots' URDFs are in
# build/robot-packages)
set -euo pipefail
bin=$1 out=$2
here="$(dirname "$0")"
configs="$here/../configs"
source "$here/figure_runs.sh"
# pair TASK MEMO_CONFIG BEYOND_CONFIG [handarm-run options of the memo's run]; $both: options of both runs
both=()
pair() {
  local task=$1 memo=$2 beyond=$3
  shift 3
  figure_run "$bin" "$memo" "$out/runs/beyond/memo/$task" "$@" ${both[@]+"${both[@]}"}
  figure_run "$bin" "$beyond" "$out/runs/beyond/beyond/$task" ${both[@]+"${both[@]}"}
  tasks+=("$task")
}
tasks=()
for task in planar_line puma_finger_threshold real/g1_thumb_line; do
  pair "${task#real/}" "$configs/$task.yaml" "$configs/beyond/matrix_gain_${task#real/}.yaml"
done
memo_split=(--set controller.arm_group=arm --set controller.hand_keeps_remainder=false --set controller.gain=adaptive)
pair wrist_in_hand_puma_small "$configs/beyond/wrist_in_hand_puma_small.yaml" \
  "$configs/beyond/wrist_in_hand_puma_small.yaml" "${memo_split[@]}" --set controller.hand_group=finger
pair wrist_in_hand_puma_long "$configs/beyond/wrist_in_hand_puma_long.yaml" \
  "$configs/beyond/wrist_in_hand_puma_long.yaml" "${memo_split[@]}" --set controller.hand_group=finger
pair wrist_in_hand_ur5_allegro "$configs/beyond/wrist_in_hand_ur5_allegro.yaml" \
  "$configs/beyond/wrist_in_hand_ur5_allegro.yaml" "${memo_split[@]}" --set controller.hand_group=index
static_rule=(--set controller.schedule.velocity_fraction=0 --set controller.schedule.acceleration_fraction=0)
for plant in ode kinematic; do
  both=(--set plant.type=$plant)
  pair dynamic_rule_puma_$plant "$configs/beyond/dynamic_rule_puma_fast.yaml" \
    "$configs/beyond/dynamic_rule_puma_fast.yaml" "${static_rule[@]}"
done
both=()
pair dynamic_rule_ur5_allegro "$configs/beyond/dynamic_rule_ur5_allegro_fast.yaml" \
  "$configs/beyond/dynamic_rule_ur5_allegro_fast.yaml" "${static_rule[@]}"
# The stack of tasks: one run, its lower tasks' errors in its own figure.csv.
pair stack_whole_hand "$configs/beyond/stack_whole_hand.yaml" "$configs/beyond/stack_whole_hand.yaml" \
  --set 'controller.stack=[]'
figure_run "$bin" "$configs/beyond/stack_ur5_allegro.yaml" "$out/runs/beyond/stack/stack_ur5_allegro"
cp "$out/runs/beyond/stack/stack_ur5_allegro/figure.csv" "$out/beyond_stack_ur5_allegro.csv"
/usr/bin/python3 "$here/beyond_figures.py" "$out/runs/beyond" "$out" "$bin/handarm-kin" "${tasks[@]}"
