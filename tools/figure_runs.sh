# Sourced by the scripts that make the figures of handarm-run configs (tools/memo_figures.sh,
# tools/plant_comparison.sh, tools/real_figures.sh), so that every figure's run is made the same way.

# figure_run BIN_DIR CONFIG RUN_DIR [handarm-run options, e.g. --set plant.type=kinematic]: one in-process run
# (no network), its tables in RUN_DIR; only its errors are shown (the summary is in RUN_DIR/summary.txt).
figure_run() {
  local bin=$1 config=$2 run_dir=$3
  shift 3
  "$bin/handarm-run" "$config" --inproc --output "$run_dir" "$@" >/dev/null
}
