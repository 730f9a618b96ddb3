#!/usr/bin/env bash
# Configures, builds and runs the whole test suite. TVSIM_BUILD_DIR (default build) and
# TVSIM_SANITIZE=ON (ASan + UBSan) select the build.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${TVSIM_BUILD_DIR:-build}
sanitize=${TVSIM_SANITIZE:-OFF}
jobs=$(nproc 2>/dev/null || echo 2)
bench=ON
[ "$sanitize" = ON ] && bench=OFF  # benchmarks measure the normal build only
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTVSIM_SANITIZE="$sanitize" -DTVSIM_BUILD_BENCH="$bench" >/dev/null
cmake --build "$build" -j"$jobs"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$(pwd)/tests/lsan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
ctest --test-dir "$build" --output-on-failure -j"$jobs" --timeout 600
