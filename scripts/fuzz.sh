#!/usr/bin/env bash
# Builds the libFuzzer targets of the scene and sweep parsers with clang (ASan + UBSan) and
# runs each for a bounded time (TVSIM_FUZZ_SECONDS, default 60). The repository's corpus
# (tests/fuzz/corpus/) and scenes seed the run; new inputs go to the build directory, not
# the repository. A crash stops the script with the input in $build/fuzz-artifacts/: add it
# to tests/fuzz/regressions/ (tests/unit/fuzz_regressions_test.cc feeds every file there to
# the parsers) and fix the parser.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${TVSIM_FUZZ_BUILD_DIR:-build-fuzz}
secs=${TVSIM_FUZZ_SECONDS:-60}
jobs=$(nproc 2>/dev/null || echo 2)
CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTVSIM_FUZZ=ON \
  -DTVSIM_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" -j"$jobs" --target fuzz_scene fuzz_sweep
mkdir -p "$build/fuzz-artifacts"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
for t in scene sweep; do
  work="$build/fuzz-corpus/$t"
  mkdir -p "$work"
  seeds=("tests/fuzz/corpus/$t" "tests/fuzz/regressions")
  if [ "$t" = scene ]; then seeds+=(scenes tests/fixtures/scenes tests/fixtures/malformed tests/fixtures/sweeps); fi
  if [ "$t" = sweep ]; then seeds+=(scenes/sweeps tests/fixtures/sweeps); fi
  existing=()
  for d in "${seeds[@]}"; do [ -d "$d" ] && existing+=("$d"); done
  echo "== fuzz_$t for $secs s"
  set +e
  "$build/tests/fuzz/fuzz_$t" -max_total_time="$secs" -max_len=16384 -timeout=10 -rss_limit_mb=2048 \
    -dict="tests/fuzz/$t.dict" -artifact_prefix="$build/fuzz-artifacts/$t-" -print_final_stats=1 \
    "$work" "${existing[@]}" >"$build/fuzz-$t.log" 2>&1
  rc=$?
  set -e
  grep -E "^#[0-9]+[[:space:]]+(INITED|DONE)|^stat::(number_of_executed_units|peak_rss)|ERROR|SUMMARY" "$build/fuzz-$t.log" || true
  if [ $rc -ne 0 ]; then
    echo "fuzz_$t found a crash: see $build/fuzz-$t.log and $build/fuzz-artifacts/" >&2
    exit 1
  fi
done
