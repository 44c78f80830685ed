#!/usr/bin/env bash
# The memo's figures (Melchiorri & Salisbury, §5-6) as figure-shaped CSVs in OUT_DIR: each is the
# figure.csv of one in-process handarm-run (its other CSVs stay in OUT_DIR/runs/NAME):
#   memo_fig7.csv      configs/memo_fig7.yaml     planar line, basic Jacobian transpose
#   memo_fig8.csv      configs/planar_line.yaml   the same with the modified scheme (Figs. 6 and 8)
#   memo_fig8_no_latch.csv configs/memo_fig8_no_latch.yaml  the same with eqs. 20-22 as written (no latch)
#   memo_fig9_10.csv   configs/memo_fig9.yaml     planar force task on the wall at x = 1.05
#   memo_fig11_13.csv  configs/default.yaml       Puma + finger straight line (ends at a singularity)
#   memo_fig11_13_threshold.csv configs/puma_finger_threshold.yaml  a line ending at a finger threshold
#   memo_fig11_13*_command.csv  the command.csv of those two runs
#   whole_hand_case*.csv configs/whole_hand_case*.yaml  the whole-hand cases of §4.6 (no figure in the memo)
# Usage: tools/memo_figures.sh BIN_DIR OUT_DIR
set -euo pipefail
bin=$1 out=$2
source "$(dirname "$0")/figure_runs.sh"
configs="$(dirname "$0")/../configs"
mkdir -p "$out/runs"
for pair in memo_fig7:memo_fig7 planar_line:memo_fig8 memo_fig8_no_latch:memo_fig8_no_latch memo_fig9:memo_fig9_10 \
  default:memo_fig11_13 puma_finger_threshold:memo_fig11_13_threshold \
  whole_hand_case1:whole_hand_case1 whole_hand_case2:whole_hand_case2 whole_hand_case3:whole_hand_case3 \
  whole_hand_case3_hand:whole_hand_case3_hand; do
  config=${pair%%:*} figure=${pair#*:}
  figure_run "$bin" "$configs/$config.yaml" "$out/runs/$config"
  cp "$out/runs/$config/figure.csv" "$out/$figure.csv"
done
# The commands of the Puma + finger lines (the smoothness of Fig. 13's joints).
cp "$out/runs/default/command.csv" "$out/memo_fig11_13_command.csv"
cp "$out/runs/puma_finger_threshold/command.csv" "$out/memo_fig11_13_threshold_command.csv"
