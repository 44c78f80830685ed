#!/usr/bin/env bash
# Lockstep ticks per second of handarm-run: the four processes (inside a private network namespace, so
# that LCM's multicast never leaves this host) and --inproc, for configs/default.yaml (Puma + finger) and
# configs/planar_line.yaml, at a 1 kHz tick (controller.period 0.001). Each case runs a short and a long
# scenario; the wall time of the whole command includes startup, the difference of the two excludes it.
# Then the real-time loop: configs/planar_line.yaml at 1 kHz on the wall clock for 60 s, four processes,
# at run.priority 0 and 50 (SCHED_FIFO for the plant and the IK; skipped where the system refuses it), and at 50
# with run.cpus and a CPU hog beside the run: its state -> command latency and the plant's steps without an
# on-time command.
# Writes one line per run to build/bench/runtime.tsv and realtime.tsv (tools/bench.sh runs this;
# bench_report.py reads them).
#   usage: tools/bench_runtime.sh [REPETITIONS]
set -euo pipefail
cd "$(dirname "$0")/.."
repetitions=${1:-5}
short=2
long=10
realtime=60
out=build/bench
work=$(mktemp -d)
hog_pid=
trap 'rm -rf "$work"; [ -z "$hog_pid" ] || kill "$hog_pid"' EXIT
mkdir -p "$out"
tsv=$out/runtime.tsv
printf "scenario\tmode\tduration_s\tticks\tticks_seen\twall_us\tload1\n" > "$tsv"

# The scenario at a 1 kHz tick for `duration` s on `clock` (default lockstep) as $work/<scenario>-<duration>.yaml;
# the robot path made absolute (it is relative to the config).
variant() {
  sed -e "s#^robot: #robot: $PWD/configs/#" \
      -e "/^controller:/,/^[^ ]/ s/^  period: [0-9.]*/  period: 0.001/" \
      -e "/^run:/,/^[^ ]/ s/^  duration: [0-9.]*/  duration: $2/" \
      -e "/^run:/,/^[^ ]/ s/^  clock: [a-z]*/  clock: ${3:-lockstep}/" "configs/$1.yaml" > "$work/$1-$2.yaml"
}

# handarm-run as four processes in a network namespace (signed, the default; or processes_unsigned: with
# run.authenticate: false, the cost of the MACs) or --inproc, its output in $log; stops the benchmark if the run did
# not complete.
log=$work/run.log
launch() {
  local mode=$1 config=$2
  local launcher=(build/bin/handarm-run "$config" --output "$work/out" --run-id bench)
  if [ "$mode" = inproc ]; then
    "${launcher[@]}" --inproc > "$log" 2>&1
  elif [ "$mode" = processes_unsigned ]; then
    tools/in-netns.sh "${launcher[@]}" --set run.authenticate=false --allow-unauthenticated > "$log" 2>&1
  else
    tools/in-netns.sh "${launcher[@]}" > "$log" 2>&1
  fi
  grep -q ': completed$' "$log" || { cat "$log" >&2; echo "bench_runtime: the run failed" >&2; exit 1; }
}

# One timed run: prints the scenario's ticks (a completed run steps them all), the ticks the launcher's
# summary saw, the wall time of the whole command (µs) and the 1-minute load average before it (the
# machine is shared: five processes on its cores feel every other job).
run() {
  local begin end load
  read -r load _ < /proc/loadavg
  begin=$(date +%s%N)
  launch "$@"
  end=$(date +%s%N)
  local seen ticks
  read -r seen ticks < <(sed -n 's/^  ticks *\([0-9]*\) of \([0-9]*\) .*/\1 \2/p' "$log")
  printf "%s\t%s\t%s\t%s\n" "$ticks" "$seen" $(( (end - begin) / 1000 )) "$load"
}

for scenario in default planar_line; do
  for duration in $short $long; do variant "$scenario" "$duration"; done
done
# Repetitions outermost: a burst of load on this shared machine spreads over every case.
for _ in $(seq "$repetitions"); do
  for scenario in default planar_line; do
    modes="processes inproc"
    [ "$scenario" = default ] && modes="processes processes_unsigned inproc"
    for mode in $modes; do
      for duration in $short $long; do
        result=$(run "$mode" "$work/$scenario-$duration.yaml")
        printf "%s\t%s\t%s\t%s\n" "$scenario" "$mode" "$duration" "$result" | tee -a "$tsv"
      done
    done
  done
done

# The plant's count of steps (on time, with a late command, without a new one) and the launcher's latency,
# at each run.priority.
variant planar_line "$realtime" realtime
# The machine's floor: how often a lone SCHED_FIFO thread wakes late for a 1 kHz deadline, for as long.
build/bin/wakeup_latency "$realtime" 50 > "$out/wakeup.tsv" ||
  { echo "bench_runtime: wakeup_latency could not run (SCHED_FIFO refused?): not measured" >&2; rm -f "$out/wakeup.tsv"; }
printf "scenario\tduration_s\tpriority\tcpus\thog\ton_time\tlate\tmissing\tp50_us\tp99_us\tmax_us\tlatency_ticks\tload1\n" \
  > "$out/realtime.tsv"
n='\([0-9]*\)'
# Cases: priority 0; priority 50; priority 50 with the plant and the IK on a CPU of their own (run.cpus) while
# a CPU hog (a busy loop, any CPU) runs beside the run: issue 16's real-time case.
cpus='{plant: [1], ik: [1], supervisor: [0], logger: [0]}'
for case in "0 - no" "50 - no" "50 pinned yes"; do
  read -r priority pinned hog <<< "$case"
  config=$work/planar_line-$realtime-$priority-$pinned.yaml
  # The share of steps missed is what is measured: the run must not fail on it (max_missed_share 1).
  sed -e "s/^run:$/run:\n  priority: $priority\n  max_missed_share: 1/" "$work/planar_line-$realtime.yaml" > "$config"
  [ "$pinned" = pinned ] && sed -i -e "s/^run:$/run:\n  cpus: $cpus/" "$config"
  [ "$hog" = yes ] && { sh -c 'while :; do :; done' & hog_pid=$!; }
  read -r load _ < /proc/loadavg
  status=0
  tools/in-netns.sh build/bin/handarm-run "$config" --output "$work/out" --run-id bench > "$log" 2>&1 || status=$?
  [ -z "$hog_pid" ] || { kill "$hog_pid"; hog_pid=; }
  if [ "$status" -ne 0 ] && grep -q 'SCHED_FIFO refused' "$log"; then
    echo "bench_runtime: run.priority $priority is refused here: not measured" >&2
    continue
  fi
  grep -q ': completed$' "$log" || { cat "$log" >&2; echo "bench_runtime: the run failed" >&2; exit 1; }
  steps=$(sed -n "s/.*real time: .*: $n steps on time, $n with a late command, $n without a new one.*/\1\t\2\t\3/p" "$log")
  latency=$(sed -n "s/^  loop latency .* p50 $n us, p99 $n us, max $n us ($n ticks).*/\1\t\2\t\3\t\4/p" "$log")
  if [ -z "$steps" ] || [ -z "$latency" ]; then
    cat "$log" >&2
    echo "bench_runtime: no real-time counts in the summary" >&2
    exit 1
  fi
  [ "$pinned" = pinned ] && cpus_column=$cpus || cpus_column=-
  printf "planar_line\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n" "$realtime" "$priority" "$cpus_column" "$hog" "$steps" "$latency" \
    "$load" | tee -a "$out/realtime.tsv"
done
