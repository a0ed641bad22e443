#!/usr/bin/env bash
# No memory growth over a long run: facetrack-bench over 2400 frames of
# franck.mp4 samples the resident size every tenth of the run; the last
# sample may exceed the one at half the run by at most 3 MB. The first half
# holds the one-time work (the focal estimate's solves, where it runs: at most
# 12, whose sparse-QR covariance leaves 3-4 MB in the heap, done by frame
# 1200 on franck.mp4). Skipped (status 77) under
# AddressSanitizer, whose quarantine grows the resident size by design.
#   memory_growth_test.sh BENCH VIDEO
set -uo pipefail
bench=$1 video=$2
if [ -n "${ASAN_OPTIONS:-}" ]; then
  echo "skipped: AddressSanitizer build"
  exit 77
fi
[ -f "$video" ] || { echo "FAIL: $video missing"; exit 1; }
out=$("$bench" --video="$video" --max_frames=2400 2>&1) || { echo "$out"; echo "FAIL: the bench failed"; exit 1; }
line=$(echo "$out" | grep "Resident memory (MB) by frame:")
echo "$line"
first=$(echo "$line" | sed -E 's/.* 1200: ([0-9.]+);.*/\1/')
last=$(echo "$line" | sed -E 's/.* ([0-9.]+);$/\1/')
awk -v a="$first" -v b="$last" 'BEGIN { d = b - a; printf "growth %.1f MB\n", d; exit !(d <= 3.0) }' ||
  { echo "FAIL: resident memory grew from $first to $last MB"; exit 1; }
