#!/usr/bin/env bash
# Memo section 7's proposals beside the memo's own scheme on the same tasks (docs/beyond.md), as figure-shaped
# CSVs in OUT_DIR: each task runs in process with the memo's config and with the proposal's (configs/beyond/;
# the tables in OUT_DIR/runs/beyond/{memo,matrix}/TASK), then tools/beyond_figures.py writes beyond_TASK.csv
# (configs/figures/beyond.json plots them). The matrix gain (memo's lambda as a matrix) on:
#   planar_line                configs/planar_line.yaml          Fig. 8's planar line
#   puma_finger_threshold      configs/puma_finger_threshold.yaml   Figs. 11-13's task, the line along -x
#   g1_thumb_line              configs/real/g1_thumb_line.yaml   the G1's arm and Dex3 thumb (build/robot-packages)
# Usage: tools/beyond_figures.sh BIN_DIR OUT_DIR    (after tools/setup.sh: the G1's URDF is in build/robot-packages)
set -euo pipefail
bin=$1 out=$2
here="$(dirname "$0")"
configs="$here/../configs"
source "$here/figure_runs.sh"
tasks=(planar_line puma_finger_threshold real/g1_thumb_line)
for task in "${tasks[@]}"; do
  name=${task#real/}
  figure_run "$bin" "$configs/$task.yaml" "$out/runs/beyond/memo/$name"
  figure_run "$bin" "$configs/beyond/matrix_gain_$name.yaml" "$out/runs/beyond/matrix/$name"
done
/usr/bin/python3 "$here/beyond_figures.py" "$out/runs/beyond" "$out" "${tasks[@]#real/}"
