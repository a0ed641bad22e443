#!/usr/bin/env bash
# Writes docs/head_tracking_results.md from the runs of scripts/evaluate.sh
# (truth, truth_no_flow, truth_no_outliers, truth_summed, truth_pinhole640,
# truth_mouth, truth_weight1, truth_rigid: each with --start_csv=build/synth;
# full, head_only, no_flow, no_outliers, summed, cauchy, pinhole640, weight1,
# rigid, mouth; those present): the thesis's
# tables 6 to 9 on the standard synthetic set, and the real videos.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/bin
synth=build/synth
runs=build/runs
out=docs/head_tracking_results.md
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# subset NAME PATTERN...: a folder of links to the truth CSVs whose names match one of the patterns.
subset() {
  local name=$1
  shift
  mkdir -p "$tmp/$name"
  for f in "$synth"/*.csv; do
    for pattern in "$@"; do
      # shellcheck disable=SC2254
      case "$(basename "$f")" in $pattern) ln -sf "$(realpath "$f")" "$tmp/$name/" ;; esac
    done
  done
  echo "$tmp/$name"
}
# table RUN TRUTH_FOLDER [eval flags]: the pose table of one run, without the MAE part.
table() {
  local run=$1 truth=$2
  shift 2
  local text
  text=$("$bin/facetrack-eval" --tracked="$runs/$run" --truth="$truth" "$@")
  awk '/^## Pose errors, MAE/{exit} NR>2' <<< "$text"
}
# compare RUN OTHER TRUTH_FOLDER [eval flags]: table 9's difference of two runs.
compare() {
  local run=$1 other=$2 truth=$3
  shift 3
  local text
  text=$("$bin/facetrack-eval" --tracked="$runs/$run" --truth="$truth" --compare="$runs/$other" --label="$run" \
    --compare_label="$other" "$@")
  sed -n '/^## Comparison/,$p' <<< "$text" | tail -n +3
}

normal=$(subset normal '*_normal.csv')
fast=$(subset fast '*_fast.csv')
mixed=$(subset mixed '*mixed*.csv')
occlusion=$(subset occlusion '*occlusion*.csv')
other=$(subset other '*mouth*' '*eyebrows*' '*light*')

{
  echo "# Head tracking results"
  echo
  echo "Measured $(date -u +%Y-%m-%d) on this project's machine ($(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'))"
  echo "with \`scripts/evaluate.sh\` and \`scripts/report.sh\`, on the standard synthetic set of \`docs/synthetic.md\`"
  echo "(42 sequences, 6200 frames, two faces). Errors as \`../shared/docs/conventions.md\` defines them: RMS per"
  echo "parameter (eq. 49), the mean over sequences (eq. 50), lost frames left out and counted."
  echo
  echo "Three readings:"
  echo
  echo "- **From the truth** (\`--start_csv\`, the runs named truth*): the tracker starts from the true pose of"
  echo "  frame 1 instead of the Viola-Jones placement, and its errors are absolute. This is the thesis's protocol"
  echo "  (section 5.1.1: \"we have to adjust our starting orientation to that of the ground truth\"), and it"
  echo "  measures what tracking itself adds. The goals of issue 4 are judged on it."
  echo "- **Viola-Jones start, aligned** (\`--first_frame\`): the whole system, with the tracker's error in its"
  echo "  first frame subtracted from every frame. The placement error of the initialisation does not subtract"
  echo "  away, though: it is a misplacement of the model on the head, which turns and scales with the head. A"
  echo "  model origin 2 px off the true pivot gives translation errors of 2 px x 2 sin(theta / 2) under a roll of"
  echo "  theta. A model too large or shifted gives the template's points the depths of other parts of the face,"
  echo "  which biases the yaw. Compare \`takeo_yrot_normal\`: e_yrot 0.20 deg from the truth, 1.19 from Viola-Jones."
  echo "- **Viola-Jones start, absolute**: the same run against the truth as rendered."
  echo
  echo "The placement itself, over the 42 first frames of the set: scale +1.3 % +- 3.0 %, roll -0.4 +- 0.6 deg,"
  echo "tx +0.6 +- 0.9 px, ty -0.1 +- 1.0 px (docs/decisions.md)."
  echo
  echo "## Normal speed, each movement type (tables 4, 5)"
  echo
  echo "From the truth:"
  echo
  table truth "$normal"
  echo
  echo "Viola-Jones start, aligned:"
  echo
  table full "$normal" --first_frame
  echo
  echo "Viola-Jones start, absolute:"
  echo
  table full "$normal"
  echo
  echo "## Fast movement with motion blur, with and without the optical-flow pre-estimation (tables 6, 7)"
  echo
  echo "From the truth, with the pre-estimation:"
  echo
  table truth "$fast"
  echo
  echo "From the truth, without it (\`--optical_flow=false\`):"
  echo
  table truth_no_flow "$fast"
  echo
  compare truth truth_no_flow "$fast"
  echo
  echo "Viola-Jones start, aligned, with the pre-estimation:"
  echo
  table full "$fast" --first_frame
  echo
  echo "Viola-Jones start, aligned, without it:"
  echo
  table no_flow "$fast" --first_frame
  echo
  compare full no_flow "$fast" --first_frame
  echo
  echo "## Mixed rotations in the Boston set's range, pinhole camera (650 px)"
  echo
  echo "From the truth, the tracker with a pinhole of 640 px (\`--focal_px=640\`):"
  echo
  table truth_pinhole640 "$mixed"
  echo
  echo "From the truth, weak perspective (the default, the thesis's):"
  echo
  table truth "$mixed"
  echo
  echo "Viola-Jones start, aligned, pinhole of 640 px:"
  echo
  table pinhole640 "$mixed" --first_frame
  echo
  echo "Viola-Jones start, aligned, weak perspective:"
  echo
  table full "$mixed" --first_frame
  echo
  echo "## Occlusion, with and without outlier removal (table 9)"
  echo
  echo "From the truth, with outlier removal in both stages:"
  echo
  table truth "$occlusion"
  echo
  echo "From the truth, without (\`--flow_outliers=false --template_outliers=false\`):"
  echo
  table truth_no_outliers "$occlusion"
  echo
  compare truth truth_no_outliers "$occlusion"
  echo
  echo "Viola-Jones start, aligned, with outlier removal:"
  echo
  table full "$occlusion" --first_frame
  echo
  echo "Viola-Jones start, aligned, without:"
  echo
  table no_outliers "$occlusion" --first_frame
  echo
  compare full no_outliers "$occlusion" --first_frame
  echo
  echo "## Expressions and illumination"
  echo
  echo "With the eyebrow tracker (the default), which deforms the model and the head template with it; the"
  echo "mouth tracker is off by default (docs/feature_tracking.md), so mouth motion still pulls the template."
  echo
  echo "From the truth:"
  echo
  table truth "$other"
  echo
  echo "Viola-Jones start, aligned:"
  echo
  table full "$other" --first_frame
  echo
  if [ -f "$runs/videos/summary.csv" ]; then
    echo "## The real videos"
    echo
    echo "\`build/bin/facetrack-track --input_dir=../shared/data/videos --out_dir=build/runs/videos --contact_sheets\`"
    echo "(the defaults: head and eyebrows, Viola-Jones start). Tracked: the share of frames with a pose; the contact"
    echo "sheets, 12 overlay frames spread over each video, show whether the pose sits on the face."
    echo
    echo "| video | frames | tracked | head losses | detector runs | ms per frame (tracking, mean) |"
    echo "|---|---|---|---|---|---|"
    tail -n +2 "$runs/videos/summary.csv" |
      awk -F, '{printf "| %s | %s | %.1f %% | %s | %s | %s |\n", $1, $4, 100 * $5, $6, $7, $8}'
    echo
    for sheet in "$runs"/videos/*.sheet.jpg; do
      name=$(basename "$sheet" .sheet.jpg)
      cp "$sheet" "docs/images/track_$name.jpg"
      echo "![$name](images/track_$name.jpg)"
      echo
    done
  fi
  echo "## Every configuration over the whole set (means)"
  echo
  echo "Runs named truth* start from the truth (absolute errors); the others from Viola-Jones (aligned)."
  echo
  echo "| run | flags | e_xrot | e_yrot | e_zrot | e_rot | e_trans | lost frames | head losses |"
  echo "|---|---|---|---|---|---|---|---|---|"
  for run in truth truth_no_flow truth_no_outliers truth_summed truth_pinhole640 truth_mouth truth_weight1 \
    truth_rigid full head_only no_flow no_outliers summed cauchy pinhole640 weight1 rigid mouth; do
    [ -d "$runs/$run" ] || continue
    flags=$(cat "$runs/$run/flags" 2>/dev/null || echo "")
    align=--first_frame
    case $run in truth*) align= ;; esac
    text=$("$bin/facetrack-eval" --tracked="$runs/$run" --truth="$synth" $align)
    grep -m1 '^| mean' <<< "$text" |
      awk -F'|' -v r="$run" -v f="$flags" '{printf "| %s | %s |%s|%s|%s|%s|%s|%s|%s|\n", r, f, $3, $4, $5, $6, $10, $11, $12}'
  done
} > "$out"
echo "report: $out"
