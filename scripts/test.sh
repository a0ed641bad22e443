#!/usr/bin/env bash
# Set-up (scripts/setup.sh), then every test through CTest on the Release
# build; then the same suite built with AddressSanitizer and
# UndefinedBehaviorSanitizer (scripts/sanitize.sh), and the fuzz targets for
# a bounded time (scripts/fuzz.sh). CI runs this (.ci/run).
#   scripts/test.sh                    # all of it (about 13 minutes on 2 cores from clean)
#   FACETRACK_QUICK=1 scripts/test.sh  # the Release suite only (about 2 minutes)
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS
scripts/setup.sh
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure -j "$(nproc)"
echo "test: Release suite passed after $((SECONDS - start)) s"
if [ "${FACETRACK_QUICK:-0}" != 1 ]; then
  scripts/sanitize.sh
  echo "test: sanitizer suite passed after $((SECONDS - start)) s"
  scripts/fuzz.sh
  echo "test: fuzzing passed after $((SECONDS - start)) s"
fi
