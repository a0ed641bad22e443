#!/usr/bin/env bash
# The whole test suite built with AddressSanitizer and UndefinedBehaviorSanitizer
# (gcc) in build-asan/: any invalid access, leak or undefined behaviour fails
# the test that caused it.
#   scripts/sanitize.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${SANITIZE_BUILD_DIR:-build-asan}
# -O1 -g1: the sanitizers' reports keep their file:line stacks, and the
# build takes about half the time of -O2 -g (solver_bench_main.cc: 52 s
# against 94), which is most of this script's time in CI.
# Built without dlib (FACETRACK_WITH_DLIB=OFF): the test run covers the
# build with only the design's packages, whose placement is the eyes'.
if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" \
    -DFACETRACK_SANITIZE=address,undefined -DFACETRACK_WITH_DLIB=OFF >/dev/null
fi
cmake -S . -B "$BUILD" -DFACETRACK_WITH_DLIB=OFF >/dev/null
cmake --build "$BUILD" -j "$(nproc)" >/dev/null
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
ctest --test-dir "$BUILD" --output-on-failure -j "$(nproc)" --timeout 1200
