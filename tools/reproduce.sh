#!/usr/bin/env bash
# Reproduces the papers' figures: builds what they need, writes every figure's CSV and PNG to out/figures/
# (issue 6; docs/figures.md says what matches the papers). Usage: tools/reproduce.sh [--repeats N]
# (N: solves per timed point of the finger paper's Figs. 4-6, default 31). Run it on an idle machine:
# Figs. 4-6 are computation times.
set -euo pipefail
cd "$(dirname "$0")/.."
out=out/figures
mkdir -p "$out"
cmake --build build -j1 --target handarm-kin handarm-finger-figures handarm-run

# configs/real/ (the memo's line and force task on example-robot-data's robots) on both plants. First, as it
# is the one that needs tools/setup.sh (build/robot-packages): without it this stops at once, saying so.
tools/real_figures.sh build/bin "$out"

# The finger paper (seeds/001_...): Figs. 2-6.
tools/finger_figures.sh build/bin "$out" "$@"

# The memo (seeds/000_...): Figs. 6-13 from handarm-run configs (in process), the whole-hand cases.
tools/memo_figures.sh build/bin "$out"
# The same memo figures on the kinematic plant (the memo's ideal system, §4.5), side by side with the ODE plant's.
tools/plant_comparison.sh build/bin "$out"
# Memo section 7's proposals beside the memo's scheme on the same tasks (docs/beyond.md).
tools/beyond_figures.sh build/bin "$out"

for spec in configs/figures/*.json; do
  /usr/bin/python3 tools/plot.py "$spec" --dir "$out"
done
