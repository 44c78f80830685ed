#!/usr/bin/env bash
# Runs every benchmark in build/ and the runtime's lockstep runs (tools/bench_runtime.sh), and writes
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
/usr/bin/python3 tools/bench_report.py "$out" bench/RESULTS.md
echo "bench: wrote bench/RESULTS.md"
