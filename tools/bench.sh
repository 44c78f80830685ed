#!/usr/bin/env bash
# Runs every benchmark in build/, the runtime's lockstep runs (tools/bench_runtime.sh) and the scaling
# tables and plot (tools/scaling.py: docs/figures/scaling.png), and writes
# bench/RESULTS.md (a table: what, ours, peer, ratio, target, machine) from their JSON and TSV output.
# Takes a few minutes; run it on an otherwise idle machine. Needs root or user namespaces (the
# multi-process runs go through tools/in-netns.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
out=build/bench
mkdir -p "$out"
for b in build/bin/bench_*; do
  name=$(basename "$b")
  echo "bench: $name"
  "$b" --benchmark_format=console --benchmark_out_format=json --benchmark_out="$out/$name.json" "$@"
done
echo "bench: runtime"
tools/bench_runtime.sh
echo "bench: scaling"
/usr/bin/python3 tools/scaling.py "$out"
/usr/bin/python3 tools/bench_report.py "$out" bench/RESULTS.md
echo "bench: wrote bench/RESULTS.md"
