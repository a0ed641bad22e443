#!/usr/bin/env bash
# Builds the libFuzzer targets of test/fuzz with clang (ASan and UBSan on) in
# build-fuzz/, and runs each for FUZZ_SECONDS (default 30) on its seed corpus
# test/fuzz/corpus/<target>/ plus, when the data folder is there, the real
# CANDIDE-3 model. New inputs found go to build-fuzz/corpus/, not into the
# source tree; a crash stops the script with the fuzzer's report and the input.
#   scripts/fuzz.sh            FUZZ_SECONDS=300 scripts/fuzz.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${FUZZ_BUILD_DIR:-build-fuzz}
SECONDS_EACH=${FUZZ_SECONDS:-30}
if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  CXX=clang++ CC=clang cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFACETRACK_FUZZ=ON \
    -DFACETRACK_BUILD_TESTS=OFF >/dev/null
fi
cmake --build "$BUILD" -j "$(nproc)" --target fuzz_wfm_parser fuzz_tracking_csv >/dev/null
data=${FACETRACK_DATA_DIR:-../shared/data}
run() {  # run TARGET SEED_DIR [EXTRA_SEED]
  local target=$1 seeds=$2 extra=${3:-}
  local work="$BUILD/corpus/$target"
  mkdir -p "$work" "$BUILD/crashes"
  cp -n "$seeds"/* "$work"/
  [ -n "$extra" ] && [ -f "$extra" ] && cp -n "$extra" "$work"/
  echo "fuzz: $target for ${SECONDS_EACH} s"
  "$BUILD/bin/$target" -max_total_time="$SECONDS_EACH" -max_len=65536 -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix="$BUILD/crashes/$target-" -print_final_stats=1 "$work" 2>"$BUILD/$target.log" ||
    { grep -B2 -A12 -E "ERROR|runtime error|SUMMARY|deadly" "$BUILD/$target.log" | head -60; echo "fuzz: $target failed; the input is in $BUILD/crashes/" >&2; exit 1; }
  grep -E "stat::number_of_executed_units|cov:" "$BUILD/$target.log" | tail -2
}
run fuzz_wfm_parser test/fuzz/corpus/wfm "$data/models/candide3.wfm"
run fuzz_tracking_csv test/fuzz/corpus/csv
echo "fuzz: no crash"
