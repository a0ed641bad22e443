#!/usr/bin/env bash
# Writes docs/head_tracking_results.md from the runs of scripts/evaluate.sh
# (full, head_only, no_flow, no_outliers, summed, cauchy, pinhole640, rigid,
# mouth; those present): the thesis's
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
compare() {
  local text
  text=$("$bin/facetrack-eval" --tracked="$runs/$1" --truth="$3" --compare="$runs/$2" --label="$1" \
    --compare_label="$2" --first_frame)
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
  echo "Two readings of every table. **Absolute**: against the truth as rendered. **Aligned** (\`--first_frame\`):"
  echo "the tracker's error in its first frame subtracted throughout, the thesis's protocol (section 5.1.1), which"
  echo "leaves what tracking adds to the Viola-Jones placement. The placement itself, over the 42 first frames of the"
  echo "set: scale -0.1 % +- 4.1 %, roll -0.7 +- 0.7 deg, tx +0.2 +- 0.9 px, ty -0.6 +- 1.5 px (docs/decisions.md)."
  echo
  echo "## Normal speed, each movement type (tables 4, 5)"
  echo
  echo "Aligned:"
  echo
  table full "$normal" --first_frame
  echo
  echo "Absolute:"
  echo
  table full "$normal"
  echo
  echo "## Fast movement with motion blur, with and without the optical-flow pre-estimation (tables 6, 7)"
  echo
  echo "With the pre-estimation (aligned):"
  echo
  table full "$fast" --first_frame
  echo
  echo "Without it (\`--optical_flow=false\`, aligned):"
  echo
  table no_flow "$fast" --first_frame
  echo
  compare full no_flow "$fast"
  echo
  echo "## Mixed rotations in the Boston set's range, pinhole camera (650 px)"
  echo
  echo "Weak perspective (the default, the thesis's), aligned:"
  echo
  table full "$mixed" --first_frame
  echo
  echo "Pinhole of 640 px (\`--focal_px=640\`), aligned:"
  echo
  table pinhole640 "$mixed" --first_frame
  echo
  echo "## Occlusion, with and without outlier removal (table 9)"
  echo
  echo "With outlier removal in both stages (aligned):"
  echo
  table full "$occlusion" --first_frame
  echo
  echo "Without (\`--flow_outliers=false --template_outliers=false\`, aligned):"
  echo
  table no_outliers "$occlusion" --first_frame
  echo
  compare full no_outliers "$occlusion"
  echo
  echo "## Expressions and illumination (aligned)"
  echo
  echo "With the eyebrow tracker (the default), which deforms the model and the head template with it; the"
  echo "mouth tracker is off by default (docs/feature_tracking.md), so mouth motion still pulls the template."
  echo
  table full "$other" --first_frame
  echo
  echo "## Every configuration over the whole set (aligned means)"
  echo
  echo "| run | flags | e_xrot | e_yrot | e_zrot | e_rot | e_trans | lost frames | head losses |"
  echo "|---|---|---|---|---|---|---|---|---|"
  for run in full head_only no_flow no_outliers summed cauchy pinhole640 rigid mouth; do
    [ -d "$runs/$run" ] || continue
    flags=$(cat "$runs/$run/flags" 2>/dev/null || echo "")
    text=$("$bin/facetrack-eval" --tracked="$runs/$run" --truth="$synth" --first_frame)
    grep -m1 '^| mean' <<< "$text" |
      awk -F'|' -v r="$run" -v f="$flags" '{printf "| %s | %s |%s|%s|%s|%s|%s|%s|%s|\n", r, f, $3, $4, $5, $6, $10, $11, $12}'
  done
} > "$out"
echo "report: $out"
