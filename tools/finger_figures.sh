#!/usr/bin/env bash
# The finger paper's figures (Bensalah et al., §V) as figure-shaped CSVs in OUT_DIR:
#   finger_fig2.csv, finger_fig3.csv  one solve per method, one row per iteration (handarm-kin ik --trace);
#                                      finger_fig2_inside.csv, finger_fig3_inside.csv towards a second goal
#   finger_fig2_run.csv, finger_fig3_run.csv  the same solves closed through the ODE plant: the figure.csv
#                                      of handarm-run configs/finger_fig2.yaml, finger_fig3.yaml (in process;
#                                      their other CSVs stay in OUT_DIR/runs/NAME), one row per tick
#   finger_fig4_5.csv, finger_fig6.csv computation times (handarm-finger-figures)
# Usage: tools/finger_figures.sh BIN_DIR OUT_DIR [--repeats N]   (N: solves per timed point, default 31)
set -euo pipefail
bin=$1 out=$2
shift 2
configs="$(dirname "$0")/../configs"
urdf="$configs/robots/shadow_index.urdf"
mkdir -p "$out"

# The goal: the end of the singular arc on which only q1 changes, 181.5291 mm from q = (-3, 0, 0, 0)
# (issue 6; the paper does not print it).
goal=$("$bin/handarm-kin" fk --urdf "$urdf" --frame fftip --q -0.38467,0,0,0 |
  /usr/bin/python3 -c 'import json, sys; print(",".join(repr(v) for v in json.load(sys.stdin)["position"]))')

# As far from the start, 90 mm from the knuckle: the bent finger's goal (*_inside.csv), as in
# handarm-finger-figures.
inside=0.0802491,0.0407441,0

# Figs. 2-3: Δx_max = 1 mm, the convergence threshold ε = 0.08 mm; the paper ignores the joint limits
# (q1 = -3 lies outside the knuckle's). One descent, as in the paper: no restarts, budget or stall detection.
for pair in 2:switched 3:msdls; do
  for target in "$goal:" "$inside:_inside"; do
    "$bin/handarm-kin" ik --urdf "$urdf" --frame fftip --position-only --seed -3,0,0,0 --solver "${pair#*:}" \
      --ignore-limits --max-step 0.001 --tol 8e-5 --max-iter 100000 \
      --restarts 0 --time-budget-us inf --stall-iterations 0 --target "${target%%:*}" \
      --trace "$out/finger_fig${pair%%:*}${target#*:}.csv" >/dev/null
  done
done

for figure in finger_fig2 finger_fig3; do
  "$bin/handarm-run" "$configs/$figure.yaml" --inproc --output "$out/runs/$figure" >/dev/null
  cp "$out/runs/$figure/figure.csv" "$out/${figure}_run.csv"
done

"$bin/handarm-finger-figures" --urdf "$urdf" --out "$out" "$@"
