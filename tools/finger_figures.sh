#!/usr/bin/env bash
# The finger paper's figures (Bensalah et al., §V) as figure-shaped CSVs in OUT_DIR, for each reading of eq. 7
# in configs/figures/finger_fig2_3.json's settings (its suffix S: "" for Δq_max = π/4, where the 1 mm Δx_max
# always wins; _eq7 for eq. 7 every iteration with a small Δq_max; _once for eq. 7 once before the loop):
#   finger_fig2S.csv, finger_fig3S.csv  one solve per method, one row per iteration (handarm-kin ik --trace);
#                                      finger_fig2S_inside.csv, finger_fig3S_inside.csv towards a second goal
#   finger_fig4_5S.csv, finger_fig6S.csv computation times (handarm-finger-figures)
# and, for the first reading only,
#   finger_fig2_run.csv, finger_fig3_run.csv  the same solves closed through the ODE plant: the figure.csv
#                                      of handarm-run configs/finger_fig2.yaml, finger_fig3.yaml (in process;
#                                      their other CSVs stay in OUT_DIR/runs/NAME), one row per tick
# Usage: tools/finger_figures.sh BIN_DIR OUT_DIR [--repeats N]   (N: solves per timed point, default 31)
set -euo pipefail
bin=$1 out=$2
shift 2
configs="$(dirname "$0")/../configs"
urdf="$configs/robots/shadow_index.urdf"
mkdir -p "$out"

# The settings, one shell assignment per line (JSON numbers printed in full).
eval "$(/usr/bin/python3 - "$configs/figures/finger_fig2_3.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))["settings"]
join = lambda v: ",".join(repr(x) for x in v)
print(f"seed={join(s['seed_rad'])} goal_q={join(s['goal_q_rad'])} inside={join(s['inside_goal_m'])}")
print(f"dx_max={s['dx_max_m']!r} epsilon={s['epsilon_m']!r}")
print("readings=(" + " ".join(f"{r['suffix'] or '-'}:{r['max_joint_step_rad']!r}:{r['increment_evaluation']}"
                             for r in s["readings"]) + ")")
PY
)"

# The goal: the end of the singular arc on which only q1 changes (issue 6; the paper does not print it).
goal=$("$bin/handarm-kin" fk --urdf "$urdf" --frame fftip --q "$goal_q" |
  /usr/bin/python3 -c 'import json, sys; print(",".join(repr(v) for v in json.load(sys.stdin)["position"]))')

for reading in "${readings[@]}"; do
  IFS=: read -r suffix max_joint_step evaluation <<<"$reading"
  [ "$suffix" = - ] && suffix=
  # Figs. 2-3: the paper ignores the joint limits (q1 = -3 lies outside the knuckle's). One descent, as in
  # the paper: no restarts, budget or stall detection.
  for pair in 2:switched 3:msdls; do
    for target in "$goal:" "$inside:_inside"; do
      "$bin/handarm-kin" ik --urdf "$urdf" --frame fftip --position-only --seed "$seed" --solver "${pair#*:}" \
        --ignore-limits --max-step "$dx_max" --max-joint-step "$max_joint_step" --increment-evaluation "$evaluation" \
        --tol "$epsilon" --max-iter 100000 --restarts 0 --time-budget-us inf --stall-iterations 0 \
        --target "${target%%:*}" --trace "$out/finger_fig${pair%%:*}$suffix${target#*:}.csv" >/dev/null
    done
  done
  "$bin/handarm-finger-figures" --urdf "$urdf" --out "$out" --max-joint-step "$max_joint_step" \
    --increment-evaluation "$evaluation" --suffix "$suffix" "$@"
done

for figure in finger_fig2 finger_fig3; do
  "$bin/handarm-run" "$configs/$figure.yaml" --inproc --output "$out/runs/$figure" >/dev/null
  cp "$out/runs/$figure/figure.csv" "$out/${figure}_run.csv"
done
