#!/usr/bin/env bash
# The whole ctest suite under AddressSanitizer + UndefinedBehaviorSanitizer: configures build-asan/
# with -DHANDARM_SANITIZE=ON (no benchmarks), builds it and runs ctest, printing the suite's wall time.
# Any ASan or UBSan report, or a leak in our code, fails its test. The sanitizer options (and the LSan
# suppressions for Debian's libraries, tools/sanitizers/lsan.supp) are set by tests/CMakeLists.txt
# for every test and the processes it starts, so a plain `ctest --test-dir build-asan` does the same.
#   tools/sanitize.sh [CTEST ARGS...]      HANDARM_JOBS=N: build jobs (default 1)
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${HANDARM_JOBS:-1}
cmake -S . -B build-asan -G Ninja -DHANDARM_SANITIZE=ON -DHANDARM_BUILD_BENCHMARKS=OFF
cmake --build build-asan -j "$jobs"
start=$(date +%s)
status=0
ctest --test-dir build-asan --output-on-failure "$@" || status=$?
echo "sanitize: ctest took $(( $(date +%s) - start )) s (exit $status)"
exit $status
