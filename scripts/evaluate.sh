#!/usr/bin/env bash
# Renders the standard synthetic set (once), tracks every sequence with the
# given tracker flags, and scores the run against the ground truth.
#   scripts/evaluate.sh NAME [facetrack-track flags...]
#   scripts/evaluate.sh full
#   scripts/evaluate.sh no_flow --optical_flow=false
# Results: build/runs/NAME/ (CSVs, errors.md, errors.csv, plots/). Uses both
# cores: two sequences are tracked at a time.
set -euo pipefail
cd "$(dirname "$0")/.."
name=${1:?usage: scripts/evaluate.sh NAME [tracker flags]}
shift
bin=build/bin
synth=build/synth
if [ ! -f "$synth/.complete" ]; then
  "$bin/facetrack-synth" --out_dir="$synth" --contact_sheet="$synth/contact_sheet.jpg"
  touch "$synth/.complete"
fi
out=build/runs/$name
mkdir -p "$out"
echo "$*" > "$out/flags"
ls "$synth"/*.avi | xargs -P "$(nproc)" -I{} sh -c \
  'tool=$0; out=$1; shift; n=$(basename "{}" .avi);
   "$tool" --video="{}" --out_csv="$out/$n.csv" --progress=false "$@" > "$out/$n.log" 2>&1 || true' \
  "$bin/facetrack-track" "$out" "$@"
"$bin/facetrack-eval" --tracked="$out" --truth="$synth" --out_md="$out/errors.md" --out_csv="$out/errors.csv" \
  --plots_dir="$out/plots" > /dev/null
echo "evaluate: $out/errors.md"
