#!/usr/bin/env bash
# Writes docs/head_tracking_results.md from the runs of scripts/evaluate.sh
# (those present): from the truth with each sequence's camera (truth_k,
# truth_k_no_flow, truth_k_no_outliers, truth_k_least_squares, truth_k_thesis_zssd:
# --true_camera
# --start_csv=build/synth),
# from the truth as a user would (truth: no intrinsics, the focal length
# estimated; truth_prior: --estimate_focal=false, the prior kept;
# truth_weak: --camera_model=weak), and from the
# detector (full: the defaults, the landmark placement; full_vj:
# --init=viola_jones, the thesis's eyes; full_k, full_prior, no_flow,
# no_outliers, least_squares, thesis_zssd, full_weak):
# the thesis's tables 4 to 9 on the standard synthetic set, the camera's
# rows, and the real videos.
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
# tables LABEL TRUTH_FOLDER EVAL_FLAGS RUN...: the table of each run present, headed by LABEL, its name and flags.
tables() {
  local label=$1 truth=$2 eval_flags=$3
  shift 3
  for run in "$@"; do
    [ -d "$runs/$run" ] || continue
    echo "$label, \`$run\` (\`$(cat "$runs/$run/flags")\`):"
    echo
    # shellcheck disable=SC2086  # none or one flag, split on purpose
    table "$run" "$truth" $eval_flags
    echo
  done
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
offaxis=$(subset offaxis '*offaxis*.csv')
turned=$(subset turned '*turned_start*.csv')
occlusion=$(subset occlusion '*occlusion*.csv')
other=$(subset other '*mouth*' '*eyebrows*' '*light*')

{
  echo "# Head tracking results"
  echo
  echo "Measured $(date -u +%Y-%m-%d) on this project's machine ($(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'))"
  echo "with \`scripts/evaluate.sh\` and \`scripts/report.sh\`, on the standard synthetic set of \`docs/synthetic.md\`"
  echo "($(ls "$synth"/*.avi | wc -l) sequences, two faces, every one through a pinhole: 0.9 frame widths, the mixed rotations"
  echo "also 0.6 and 1.4; \`docs/camera.md\`). Errors as \`docs/conventions.md\` defines them: RMS per"
  echo "parameter (eq. 49), the mean over sequences (eq. 50), lost frames left out and counted."
  echo
  echo "Readings:"
  echo
  echo "- **From the truth** (\`--start_csv\`, runs named truth*): the tracker starts from the true pose of frame 1,"
  echo "  as the thesis does (section 5.1.1), and its errors are absolute. \`truth_k\` is also given each"
  echo "  sequence's camera (\`--true_camera\`, its \`<name>.camera.txt\`): what tracking itself adds. \`truth\`"
  echo "  is given no intrinsics, as a user's run is: the focal length is estimated from the video where the head"
  echo "  turns enough, else the prior of one frame width; \`truth_prior\` keeps the prior (\`--estimate_focal=false\`)."
  echo "- **Detector start, aligned** (\`--first_frame\`): the whole system, with the tracker's error in its"
  echo "  first frame subtracted from every frame. A misplacement of the model on the head (too large, shifted)"
  echo "  does not subtract away: it turns and scales with the head, and under a pinhole it also puts the"
  echo "  model at the wrong depth. The placement's roll is corrected from its views at frame 28"
  echo "  (\`--placement_views\`, docs/placement.md): the aligned rows count that step as error, the"
  echo "  absolute ones its effect on the pose."
  echo "  Where the head turns 20 degrees, the placement's scale, position and roll are refined with the"
  echo "  focal estimate and the input tracked again from there (\`--focal_placement_rounds\`, docs/camera.md)."
  echo "- **Detector start, absolute**: the same run against the truth as rendered."
  echo "- The detector's start is the landmark placement (\`docs/placement.md\`); \`full_vj\` is the thesis's"
  echo "  placement from the eyes (\`--init=viola_jones\`). The set's heads have CANDIDE's mean shape with the"
  echo "  photos' textures warped onto them, which the eyes' placement matches by construction."
  echo
  echo "## Normal speed, each movement type (tables 4, 5)"
  echo
  echo "From the truth, each sequence's camera given:"
  echo
  table truth_k "$normal"
  echo
  echo "Detector start, aligned:"
  echo
  table full "$normal" --first_frame
  echo
  echo "Detector start, absolute:"
  echo
  table full "$normal"
  echo
  echo "## Fast movement with motion blur, with and without the optical-flow pre-estimation (tables 6, 7)"
  echo
  echo "From the truth, with the pre-estimation:"
  echo
  table truth_k "$fast"
  echo
  echo "From the truth, without it (\`--optical_flow=false\`):"
  echo
  table truth_k_no_flow "$fast"
  echo
  compare truth_k truth_k_no_flow "$fast"
  echo
  echo "Detector start, aligned, with the pre-estimation:"
  echo
  table full "$fast" --first_frame
  echo
  echo "Detector start, aligned, without it:"
  echo
  table no_flow "$fast" --first_frame
  echo
  compare full no_flow "$fast" --first_frame
  echo
  for part in mixed offaxis; do
    folder=$mixed
    if [ "$part" = mixed ]; then
      echo "## Mixed rotations in the Boston set's range, through three lenses (0.6, 0.9, 1.4 frame widths)"
    else
      folder=$offaxis
      echo "## Off the optical axis: the head 12 cm to either side while it turns"
    fi
    echo
    tables "From the truth" "$folder" "" truth_k truth truth_prior truth_weak
    tables "Detector start, aligned" "$folder" --first_frame full_k full full_vj full_prior full_weak
  done
  echo "## Turned at the start: the first frame 20 degrees to the side, 10 down and 8 rolled"
  echo
  echo "The landmark placement sees the turn in the first frame (docs/placement.md, \"A turned face\"). Absolute"
  echo "errors: aligned at the first frame, the placement's own error would drop out."
  echo
  echo "From the truth, each sequence's camera given:"
  echo
  table truth_k "$turned"
  echo
  tables "Detector start, absolute" "$turned" "" full full_vj
  echo "## Occlusion, with and without outlier removal (table 9)"
  echo
  echo "From the truth, with outlier removal in both stages:"
  echo
  table truth_k "$occlusion"
  echo
  echo "From the truth, without (\`--flow_outliers=false --template_outliers=false\`):"
  echo
  table truth_k_no_outliers "$occlusion"
  echo
  compare truth_k truth_k_no_outliers "$occlusion"
  echo
  if [ -d "$runs/truth_k_least_squares" ]; then
    echo "From the truth, with outlier removal but the thesis's least squares in the frame"
    echo "(\`--flow_loss=none --template_loss=none\`, docs/robust_fitting.md):"
    echo
    table truth_k_least_squares "$occlusion"
    echo
    compare truth_k truth_k_least_squares "$occlusion"
    echo
  fi
  if [ -d "$runs/truth_k_thesis_zssd" ]; then
    echo "From the truth, with outlier removal but the template's light and contrast measured over every point"
    echo "and every frame judged on eq. 26 alone, as the thesis (\`--template_normalization_mads=0"
    echo "--occluded_agreement_px=0\`, docs/robust_fitting.md, \"Occluders on a low-contrast face\"):"
    echo
    table truth_k_thesis_zssd "$occlusion"
    echo
    compare truth_k truth_k_thesis_zssd "$occlusion"
    echo
  fi
  echo "Detector start, aligned, with outlier removal:"
  echo
  table full "$occlusion" --first_frame
  echo
  echo "Detector start, aligned, without:"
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
  echo "From the truth, each sequence's camera given:"
  echo
  table truth_k "$other"
  echo
  echo "Detector start, aligned:"
  echo
  table full "$other" --first_frame
  echo
  if [ -f "$runs/videos/summary.csv" ]; then
    echo "## The real videos"
    echo
    echo "\`build/bin/facetrack-track --input_dir=../shared/data/videos --out_dir=build/runs/videos --contact_sheets\`"
    echo "(the defaults: head and eyebrows, the landmark placement). Tracked: the share of frames with a pose; the contact"
    echo "sheets, 12 overlay frames spread over each video, show whether the pose sits on the face."
    echo
    echo "| video | frames | tracked | head losses | detector runs | ms per frame (tracking, mean) | focal length (px) |"
    echo "|---|---|---|---|---|---|---|"
    # The camera's columns counted from the row's end: the quoted input
    # and message before them may hold commas.
    tail -n +2 "$runs/videos/summary.csv" |
      awk -F, '{printf "| %s | %s | %.1f %% | %s | %s | %s | %s (%s) |\n", $1, $4, 100 * $5, $6, $7, $8, $(NF-4), $(NF-5)}'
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
  echo "Runs named truth* start from the truth (absolute errors); the others from the detector (aligned)."
  echo
  echo "| run | flags | e_xrot | e_yrot | e_zrot | e_rot | e_trans | lost frames | head losses |"
  echo "|---|---|---|---|---|---|---|---|---|"
  for run in truth_k truth_k_no_flow truth_k_no_outliers truth_k_least_squares truth_k_thesis_zssd truth truth_prior \
    truth_weak full full_vj full_k full_prior full_weak no_flow no_outliers least_squares thesis_zssd mouth; do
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
