#!/usr/bin/env bash
# Configures, builds and runs the whole test suite. TVSIM_BUILD_DIR (default build) and
# TVSIM_SANITIZE=ON (ASan + UBSan) select the build; TVSIM_FUZZ=ON (with CC=clang
# CXX=clang++) also builds the libFuzzer targets in it, for scripts/fuzz.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${TVSIM_BUILD_DIR:-build}
sanitize=${TVSIM_SANITIZE:-OFF}
fuzz=${TVSIM_FUZZ:-OFF}
jobs=$(nproc 2>/dev/null || echo 2)
bench=ON
flags=()  # the build type's flags are CMakeLists.txt's (-O2 -g1)
if [ "$sanitize" = ON ]; then
  bench=OFF  # benchmarks measure the normal build only
  flags=(-DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG")
fi
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo "${flags[@]}" -DTVSIM_SANITIZE="$sanitize" -DTVSIM_FUZZ="$fuzz" -DTVSIM_BUILD_BENCH="$bench" \
  "${launcher[@]}" >/dev/null
cmake --build "$build" -j"$jobs"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$(pwd)/tests/lsan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
skip=()
if [ "$sanitize" = ON ]; then
  # Long numerical checks run in the normal build only: tests/sanitizer_skip.txt says why.
  skip=(-E "^($(grep -v -e '^#' -e '^$' tests/sanitizer_skip.txt | paste -sd'|'))")
  while read -r re; do  # an entry that names no test has gone stale
    if ! ctest --test-dir "$build" -N -R "^($re)" | grep -q "Test *#"; then
      echo "error: tests/sanitizer_skip.txt: '$re' matches no test" >&2
      exit 1
    fi
  done < <(grep -v -e '^#' -e '^$' tests/sanitizer_skip.txt)
fi
ctest --test-dir "$build" --output-on-failure -j"$jobs" --timeout 600 "${skip[@]}"
