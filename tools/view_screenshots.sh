#!/usr/bin/env bash
# The README's pictures of handarm-run view (docs/figures/view_*.png), made by the headless chromium the tests
# use: the memo's Puma + finger experiment (configs/default.yaml) at 3 s and the force task
# (configs/memo_fig9.yaml) at 10 s, pressing the wall.
#   tools/view_screenshots.sh [BUILD_DIR]        (default build/)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
shoot() {  # CONFIG TIME PNG
  "$build/bin/handarm-run" "configs/$1.yaml" --inproc --output "$work/$1" > /dev/null
  "$build/bin/handarm-run" view "$work/$1" > /dev/null
  chromium --headless --no-sandbox --disable-gpu --use-angle=swiftshader --enable-unsafe-swiftshader --no-first-run \
    --hide-scrollbars --user-data-dir="$work/profile" --window-size=1200,640 --virtual-time-budget=4000 \
    --screenshot="$3" "file://$work/$1/view.html#t=$2" 2> /dev/null
  echo "$3"
}
shoot default 3.0 docs/figures/view_puma_finger.png
shoot memo_fig9 10.0 docs/figures/view_force.png
