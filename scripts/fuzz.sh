#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/) with clang under ASan + UBSan and runs
# each on a copy of its committed seed corpus for SECONDS (default 10).
# Usage: [FUZZ_SEED=N] scripts/fuzz.sh [SECONDS] [TARGET…]
# FUZZ_SEED (default 1) fixes libFuzzer's mutations, so that a bounded run (CI's)
# explores the same inputs each time and fails only when the code changes;
# FUZZ_SEED=0 takes a random seed, for long runs by hand.
# A crash leaves its input in build-fuzz/crashes/ and fails the run; it then
# becomes a regression test (docs/recordings.md, "Fuzzing").
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
seconds=${1:-10}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_mkv fuzz_bag fuzz_session_files fuzz_png)
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DBREATHCAM_FUZZ=ON -DBREATHCAM_BUILD_TESTS=OFF -DBREATHCAM_BUILD_BENCH=OFF > /dev/null
cmake --build build-fuzz --target "${targets[@]}"
mkdir -p build-fuzz/crashes
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
for t in "${targets[@]}"; do
  work=$(mktemp -d)
  cp -r "fuzz/corpus/$t/." "$work/" 2>/dev/null || true
  echo "== $t: $seconds s"
  rc=0
  ./build-fuzz/fuzz/$t "$work" -seed="${FUZZ_SEED:-1}" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=4096 \
    -artifact_prefix=build-fuzz/crashes/$t- -print_final_stats=1 > build-fuzz/$t.log 2>&1 || rc=$?
  grep -E "^stat::number_of_executed_units|^Done [0-9]+ runs" build-fuzz/$t.log || true
  rm -rf "$work"
  # A slow input (over 10 s) is reported, not failed: the machine's speed varies.
  for slow in build-fuzz/crashes/$t-slow-unit-*; do
    if [ -e "$slow" ]; then
      echo "fuzz: warning: $t: a slow input, kept in build-fuzz/" >&2
      mv "$slow" build-fuzz/
    fi
  done
  if [ "$rc" -ne 0 ] || ls build-fuzz/crashes/$t-* > /dev/null 2>&1; then
    tail -40 build-fuzz/$t.log >&2
    echo "fuzz: $t failed (exit $rc); its input, if any, is in build-fuzz/crashes/" >&2
    exit 1
  fi
done
