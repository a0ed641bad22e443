#!/usr/bin/env bash
# Renders the standard synthetic set (once), tracks every sequence with the
# given tracker flags, and scores the run against the ground truth.
#   scripts/evaluate.sh NAME [facetrack-track flags...]
#   scripts/evaluate.sh full
#   scripts/evaluate.sh no_flow --optical_flow=false
# Results: build/runs/NAME/ (CSVs, errors.md, errors.csv, plots/; the batch's
# summary.csv and logs). Uses every core: facetrack-track's batch mode.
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
"$bin/facetrack-track" --input_dir="$synth" --out_dir="$out" --jobs="$(nproc)" --progress=false "$@" \
  > "$out/batch.log" 2>&1 || true
"$bin/facetrack-eval" --tracked="$out" --truth="$synth" --out_md="$out/errors.md" --out_csv="$out/errors.csv" \
  --plots_dir="$out/plots" > /dev/null
echo "evaluate: $out/errors.md"
