#!/usr/bin/env bash
# The configs of configs/real/ (the memo's straight line and force task on robots of example-robot-data) as
# figure-shaped CSVs in OUT_DIR, the ODE plant's and the kinematic plant's side by side: each config runs in
# process on both (--set plant.type=...; the tables in OUT_DIR/runs/real/PLANT/NAME), then
# tools/real_figures.py writes real_NAME.csv (configs/figures/real_lines.json, real_presses.json plot them)
# and real_summary.csv (the numbers docs/figures.md quotes).
# Usage: tools/real_figures.sh BIN_DIR OUT_DIR    (after tools/setup.sh: the URDFs are in build/robot-packages)
set -euo pipefail
bin=$1 out=$2
here="$(dirname "$0")"
source "$here/figure_runs.sh"
# The robots' package_paths point there; without it every run would fail on its first package:// URI.
if [ ! -d "$here/../build/robot-packages/example-robot-data" ]; then
  echo "real_figures.sh: build/robot-packages/example-robot-data is missing (the URDFs of configs/real/):" \
    "run tools/setup.sh, which installs example-robot-data and links it there" >&2
  exit 1
fi
configs=(g1_thumb_line ur5_allegro_index_line ur5_allegro_index_press g1_thumb_press)
for config in "${configs[@]}"; do
  for plant in ode kinematic; do
    figure_run "$bin" "$here/../configs/real/$config.yaml" "$out/runs/real/$plant/$config" --set plant.type=$plant
  done
done
/usr/bin/python3 "$here/real_figures.py" "$out/runs/real" "$out" "${configs[@]}"
