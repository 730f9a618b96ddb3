#!/usr/bin/env bash
# Configures, builds and runs the whole test suite. TVSIM_BUILD_DIR (default build) and
# TVSIM_SANITIZE=ON (ASan + UBSan) select the build.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${TVSIM_BUILD_DIR:-build}
sanitize=${TVSIM_SANITIZE:-OFF}
jobs=$(nproc 2>/dev/null || echo 2)
bench=ON
# Line tables only (-g1): backtraces and sanitizer reports keep file:line, and objects are
# a tenth of the size, so compiling and linking the suite is much faster than with -g.
flags="-O2 -g1 -DNDEBUG"
if [ "$sanitize" = ON ]; then
  bench=OFF  # benchmarks measure the normal build only
  flags="-O1 -g1 -DNDEBUG"
fi
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="$flags" -DTVSIM_SANITIZE="$sanitize" -DTVSIM_BUILD_BENCH="$bench" \
  "${launcher[@]}" >/dev/null
cmake --build "$build" -j"$jobs"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$(pwd)/tests/lsan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
ctest --test-dir "$build" --output-on-failure -j"$jobs" --timeout 600
