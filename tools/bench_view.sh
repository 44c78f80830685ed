#!/usr/bin/env bash
# The 3-D view's performance (issue 18): the page of a 100,000-tick run of the 15-joint whole hand
# (Puma 560 + Salisbury hand, configs/whole_hand_case1.yaml) in headless chromium: how long it takes to load
# (navigation start to the scene drawn, its data parsed) and the frame rate it keeps playing the run
# (#bench=N: N frames, each a new row drawn and finished on the GPU, timed by the browser's clock).
# Not a test: the numbers depend on the machine and its load (printed with `uptime`).
#   tools/bench_view.sh [BUILD_DIR]        (default build/)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
ticks=100000
config=configs/whole_hand_case1.yaml
period=$("$build/bin/handarm-run" check "$config" | sed -n 's/.* ticks of \([0-9.e-]*\) s).*/\1/p')
duration=$(python3 -c "print($ticks * $period)")
echo "bench_view: running $config for $duration s ($ticks ticks) in process"
"$build/bin/handarm-run" "$config" --inproc --output "$work/run" --set "run.duration=$duration" > "$work/run.out"
"$build/bin/handarm-run" view "$work/run" > /dev/null
echo "bench_view: view.html $(du -h "$work/run/view.html" | cut -f1), state.csv $(du -h "$work/run/state.csv" | cut -f1)"
uptime
for attempt in 1 2 3; do
  chromium --headless --no-sandbox --disable-gpu --use-angle=swiftshader --enable-unsafe-swiftshader --no-first-run \
    --hide-scrollbars --user-data-dir="$work/profile" --window-size=1200,800 --virtual-time-budget=1000 --dump-dom \
    "file://$work/run/view.html#bench=300" 2> /dev/null |
    sed -n 's/.*<pre id="handarm-performance"[^>]*>\(.*\)<\/pre>.*/\1/p' | sed 's/&quot;/"/g'
done
