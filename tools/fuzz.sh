#!/usr/bin/env bash
# Builds the libFuzzer harnesses of fuzz/ with clang (ASan + UBSan) in build-fuzz/ and runs each for
# SECONDS (default 60) from its seed corpus fuzz/corpus/<name>/. New inputs a fuzzer finds go to
# build-fuzz/fuzz/corpus/<name>/, a crashing input to build-fuzz/fuzz/crashes/<name>/, its log to
# build-fuzz/fuzz/<name>.log. Exits 1 if any fuzzer found a crash, a leak or a timeout.
#   tools/fuzz.sh [SECONDS]        HANDARM_JOBS=N: build jobs (default 1)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
jobs=${HANDARM_JOBS:-1}

if ! command -v clang++ >/dev/null; then
  echo "fuzz: clang++ not found: apt-get install clang libclang-rt-14-dev (tools/setup.sh installs them)" >&2
  exit 1
fi
if [ ! -f build-fuzz/build.ninja ]; then
  cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DHANDARM_FUZZ=ON \
        -DHANDARM_BUILD_TESTS=OFF -DHANDARM_BUILD_BENCHMARKS=OFF
fi
cmake --build build-fuzz -j "$jobs" --target fuzzers

export LSAN_OPTIONS=suppressions=$PWD/tools/sanitizers/lsan.supp  # leaks in Debian's libraries, each explained
failed=()
for seeds in fuzz/corpus/*/; do
  name=$(basename "$seeds")
  out=build-fuzz/fuzz
  mkdir -p "$out/corpus/$name" "$out/crashes/$name"
  echo "fuzz: $name for ${seconds} s"
  if build-fuzz/bin/fuzz_"$name" -max_total_time="$seconds" -timeout=10 -artifact_prefix="$out/crashes/$name/" \
       "$out/corpus/$name" "$seeds" >"$out/$name.log" 2>&1; then
    grep -E '^(#[0-9]+\s+DONE|Done)' "$out/$name.log" | tail -1 || true
  else
    echo "fuzz: $name FAILED: $out/$name.log, input in $out/crashes/$name/" >&2
    failed+=("$name")
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: failed: ${failed[*]}" >&2
  exit 1
fi
echo "fuzz: all fuzzers ran ${seconds} s without a finding"
