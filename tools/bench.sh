#!/usr/bin/env bash
# Runs every benchmark in build/, the Python ones (bench/python_peers.py, bench/real_robots.py), the runtime's
# lockstep runs (tools/bench_runtime.sh) and the scaling tables and plot (tools/scaling.py:
# docs/figures/scaling.png), and writes bench/RESULTS.md (a table: what, ours, peer, ratio, target, machine)
# from their JSON and TSV output. Takes a few minutes; run it on an otherwise idle machine. Needs root or user
# namespaces (the multi-process runs go through tools/in-netns.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
out=build/bench
mkdir -p "$out"

# Pinocchio, the kinematics benchmark's second peer: the headers of the `pin` wheel (and of its cmeel-boost
# dependency); bench_kinematics is rebuilt against them. They come from build/venv, the real_robots tests'
# venv that tools/setup.sh makes (pin 4.1.0, tools/requirements-real-robots.txt); without it, from pin
# installed into the bench-only venv, where bench/python_peers.py installs the Python peers (pin among them)
# in any case. Without network or pip the benchmark runs without it and RESULTS.md says so.
venv=$out/venv
pin_version=4.1.0
has_pin() {  # $1: a venv holding pin $pin_version
  [ -x "$1/bin/python" ] &&
    [ "$("$1/bin/python" -c 'import importlib.metadata as m; print(m.version("pin"))' 2>/dev/null)" = "$pin_version" ]
}
pin_venv=build/venv
if ! has_pin "$pin_venv"; then
  pin_venv=$venv
  if ! has_pin "$venv"; then
    echo "bench: installing pin $pin_version into $venv (Pinocchio's headers)"
    python3 -m venv "$venv" && "$venv/bin/python" -m pip install -q "pin==$pin_version" ||
      echo "bench: could not install pin; bench_kinematics runs without Pinocchio"
  fi
fi
if has_pin "$pin_venv"; then
  prefix=$("$pin_venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/cmeel.prefix
  cmake -S . -B build -DHANDARM_PINOCCHIO_PREFIX="$(realpath "$prefix")" > /dev/null
  cmake --build build --target bench_kinematics
fi
for b in build/bin/bench_*; do
  name=$(basename "$b")
  echo "bench: $name"
  "$b" --benchmark_format=console --benchmark_out_format=json --benchmark_out="$out/$name.json" "$@"
done
# The Python side (issue 15): handarm from Python beside pin, roboticstoolbox-python, pytracik and ikpy, which it
# installs into the same bench-only venv (a peer that does not install is skipped with a note).
echo "bench: python_peers"
/usr/bin/python3 bench/python_peers.py --venv "$venv" --out "$out/python_peers.json" ||
  echo "bench: python_peers failed; RESULTS.md says not measured"
# Issue 25: every tip of the arms and hands of example-robot-data (tests/real_robots/robots.txt), handarm beside
# TRAC-IK (from the same bench-only venv) and Pinocchio (from build/venv, the real_robots tests' venv).
echo "bench: real_robots"
/usr/bin/python3 bench/real_robots.py --venv "$venv" --out "$out/real_robots.json" ||
  echo "bench: real_robots failed; RESULTS.md says not measured"
# Issue 29: the stack of tasks beside pink (installed into the same bench-only venv) on the same grasp.
echo "bench: task_stack_peers"
/usr/bin/python3 bench/task_stack_peers.py --venv "$venv" --out "$out/task_stack_peers.json" ||
  echo "bench: task_stack_peers failed; RESULTS.md says not measured"
echo "bench: runtime"
tools/bench_runtime.sh
echo "bench: scaling"
/usr/bin/python3 tools/scaling.py "$out"
/usr/bin/python3 tools/bench_report.py "$out" bench/RESULTS.md
echo "bench: wrote bench/RESULTS.md"
