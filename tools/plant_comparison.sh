#!/usr/bin/env bash
# The memo's figures on the kinematic plant (plant.type kinematic, the memo's "ideal system" of §4.5), beside
# the ODE plant's that tools/memo_figures.sh wrote to OUT_DIR: each config runs once more in process with
# --set plant.type=kinematic (its tables in OUT_DIR/kinematic/NAME), then tools/plant_comparison.py writes
# the side-by-side CSVs (plants_*.csv) and the per-plant summary (plants_summary.csv) to OUT_DIR.
# Usage: tools/plant_comparison.sh BIN_DIR OUT_DIR    (after tools/memo_figures.sh BIN_DIR OUT_DIR)
set -euo pipefail
bin=$1 out=$2
here="$(dirname "$0")"
source "$here/figure_runs.sh"
mkdir -p "$out/kinematic"
for config in memo_fig7 planar_line memo_fig9 default; do
  figure_run "$bin" "$here/../configs/$config.yaml" "$out/kinematic/$config" --set plant.type=kinematic
done
/usr/bin/python3 "$here/plant_comparison.py" "$out" "$out/kinematic" "$out"
