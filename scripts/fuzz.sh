#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (the whole of tvsim instrumented, ASan + UBSan)
# and runs each for a bounded time. The budget is the same as with two targets of
# TVSIM_FUZZ_SECONDS each (default 60, so 120 s in all): the scene and sweep readers get
# half of it each, the world fuzzer (read, build, check, step) the other half; the readers
# of run directories (report, plot) get another half (150 s in all). The
# repository's corpus (tests/fuzz/corpus/) and scenes seed the runs; new inputs go to the
# build directory, not the repository. A crash stops the script with the input in
# $build/fuzz-artifacts/: add it to tests/fuzz/regressions/ (tests/unit/fuzz_regressions_test.cc
# feeds every file there to the readers) and fix the code. The executions and the edges
# (coverage) each target reached are printed at the end.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${TVSIM_FUZZ_BUILD_DIR:-build-fuzz}
secs=${TVSIM_FUZZ_SECONDS:-60}
jobs=$(nproc 2>/dev/null || echo 2)
CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTVSIM_FUZZ=ON \
  -DTVSIM_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" -j"$jobs" --target fuzz_scene fuzz_sweep fuzz_world fuzz_rundir
mkdir -p "$build/fuzz-artifacts"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# The same suppressions as the suite's (third-party process-lifetime caches only).
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$(pwd)/tests/lsan.supp:print_suppressions=0}
summary=()
for t in scene sweep world rundir; do
  case $t in
    scene) budget=$(( (secs + 1) / 2 )); seeds=(tests/fuzz/corpus/scene tests/fuzz/regressions scenes tests/fixtures/scenes tests/fixtures/malformed tests/fixtures/startup) ;;
    sweep) budget=$(( (secs + 1) / 2 )); seeds=(tests/fuzz/corpus/sweep tests/fuzz/regressions scenes/sweeps scenes/studies tests/fixtures/sweeps) ;;
    world) budget=$secs; seeds=(tests/fuzz/corpus/world tests/fixtures/startup) ;;
    rundir) budget=$(( (secs + 1) / 2 )); seeds=(tests/fuzz/corpus/rundir) ;;
  esac
  dict=tests/fuzz/$t.dict
  [ "$t" = world ] && dict=tests/fuzz/scene.dict
  work="$build/fuzz-corpus/$t"
  mkdir -p "$work"
  existing=()
  for d in "${seeds[@]}"; do [ -d "$d" ] && existing+=("$d"); done
  echo "== fuzz_$t for $budget s"
  set +e
  "$build/tests/fuzz/fuzz_$t" -max_total_time="$budget" -max_len=16384 -timeout=10 -rss_limit_mb=2048 \
    -dict="$dict" -artifact_prefix="$build/fuzz-artifacts/$t-" -print_final_stats=1 \
    "$work" "${existing[@]}" >"$build/fuzz-$t.log" 2>&1
  rc=$?
  set -e
  grep -Ei "^#[0-9]+[[:space:]]+(INITED|DONE)|^stat::(number_of_executed_units|peak_rss)|error|SUMMARY" "$build/fuzz-$t.log" || true
  execs=$(grep -Eo "^stat::number_of_executed_units: *[0-9]+" "$build/fuzz-$t.log" | grep -Eo "[0-9]+$" || echo "?")
  edges=$(grep -E "^#[0-9]+[[:space:]]+DONE" "$build/fuzz-$t.log" | grep -Eo "cov: [0-9]+" | grep -Eo "[0-9]+" || echo "?")
  summary+=("fuzz_$t: $execs executions, $edges edges in $budget s")
  if [ $rc -ne 0 ]; then
    echo "fuzz_$t failed (exit $rc: a crash, a leak or bad options): see $build/fuzz-$t.log and $build/fuzz-artifacts/" >&2
    exit 1
  fi
done
printf '%s\n' "${summary[@]}"
