#!/usr/bin/env bash
# Batch runs of facetrack-track, from CTest (test/tools/CMakeLists.txt):
#   batch_test.sh bad_inputs|kill_and_resume TRACK SYNTH MAKE_INPUTS WORK_DIR
# bad_inputs: one batch of two good videos and every bad input of issue 7;
#   each bad input has its status and message in the summary, the good ones
#   (and the grey, colour and 16-bit frames) are tracked, the batch exits 1.
# kill_and_resume: a batch killed part-way leaves only complete outputs, and
#   --resume then ends with every CSV identical to an uninterrupted run's.
set -uo pipefail
mode=$1 track=$2 synth=$3 make_inputs=$4 work=$5
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work"
{ "$synth" --only=lenna_yrot_normal --frames=40 --out_dir="$work/src" && "$synth" --only=takeo_xrot_normal --frames=40 --out_dir="$work/src"; } >/dev/null ||
  fail "could not render the good videos"
"$make_inputs" "$work/src/lenna_yrot_normal.avi" "$work/in" >/dev/null || fail "could not write the inputs"

# summary_field NAME COLUMN: a column of the input's row in summary.csv (2: status, 4: frames, 12: message).
summary_field() {
  awk -F, -v name="$1" -v col="$2" '$1 == name { n = split($0, f, ","); if (col < 12) print f[col];
    else { sub(/^([^,]*,){10}"[^"]*",/, ""); print } }' "$3"
}

case $mode in
bad_inputs)
  cat >"$work/list.txt" <<LIST
# good
src/lenna_yrot_normal.avi
src/takeo_xrot_normal.avi
in/grey
in/colour
in/sixteen_bit
# bad
in/missing.mp4
in/not_a_video.mp4
in/zero_bytes.mp4
in/truncated.avi
in/corrupt.avi
in/empty_folder
in/no_face.avi
in/size_change
in/one_pixel
in/huge
LIST
  "$track" --input_list="$work/list.txt" --out_dir="$work/out" --jobs=2 >"$work/stdout.txt" 2>"$work/stderr.txt"
  status=$?
  cat "$work/stdout.txt" "$work/stderr.txt"
  [ "$status" = 1 ] || fail "batch exit status $status, expected 1 (some inputs failed)"
  summary="$work/out/summary.csv"
  [ "$(wc -l <"$summary")" = 16 ] || fail "summary.csv has $(wc -l <"$summary") lines, expected 16"
  # name  expected-status  message-regex
  while read -r name want regex; do
    got=$(summary_field "$name" 2 "$summary")
    message=$(summary_field "$name" 12 "$summary")
    [ "$got" = "$want" ] || fail "$name: status '$got', expected $want (message: $message)"
    if [ "$regex" != "-" ]; then
      echo "$message" | grep -Eq -- "$regex" || fail "$name: message '$message' does not match '$regex'"
      echo "$message" | grep -q "in/" || fail "$name: message '$message' does not name the input"
    fi
  done <<EXPECT
lenna_yrot_normal 0 -
takeo_xrot_normal 0 -
grey 0 -
colour 0 -
sixteen_bit 0 -
missing 1 missing.mp4:.no.such.file
not_a_video 1 not_a_video.mp4:.cannot.open.as.a.video
zero_bytes 1 zero_bytes.mp4:.the.file.is.empty
truncated 1 truncated.avi:.the.video.ended.after.[0-9]+.of.its.40.frames
corrupt 1 corrupt.avi:.the.video.ended.after|corrupt.avi:.no.frame.could.be.read|corrupt.avi:.cannot
empty_folder 1 empty_folder:.no.images.in.the.folder
no_face 3 no_face.avi:.no.face.was.found
size_change 0 -
one_pixel 3 one_pixel:.no.face.was.found
huge 0 -
EXPECT
  for name in lenna_yrot_normal takeo_xrot_normal grey colour sixteen_bit; do
    frames=$(summary_field "$name" 4 "$summary")
    share=$(summary_field "$name" 5 "$summary")
    [ "$frames" = 40 ] || fail "$name: $frames frames, expected 40"
    awk -v s="$share" 'BEGIN { exit !(s >= 0.95) }' || fail "$name: tracked share $share < 0.95"
    [ "$(wc -l <"$work/out/$name.csv")" = 41 ] || fail "$name.csv is not 40 rows"
    # The camera tracked through, before the settings: the prior of one
    # frame width or an estimate, the principal point at the frame's centre.
    camera=$(awk -F, -v name="$name" '$1 == name { print $(NF-5), $(NF-4), $(NF-3), $(NF-2), $(NF-1) }' "$summary")
    echo "$camera" | awk '{ exit !(($1 == "prior" && $2 == "640.0" || $1 == "estimated" && $2 > 0) && $3 == $2 &&
      $4 == "319.5" && $5 == "239.5") }' || fail "$name: camera '$camera' in the summary"
  done
  head -1 "$summary" | grep -q ',replacements,camera,fx,fy,cx,cy,settings$' || fail "summary header: $(head -1 "$summary")"
  # An input never read has no camera.
  [ "$(awk -F, '$1 == "missing" { print $(NF-5) $(NF-4) }' "$summary")" = "" ] || fail "missing input: a camera"
  # The same frames as grey, colour and 16-bit give the same poses.
  for variant in grey sixteen_bit; do
    cmp -s <(cut -d, -f6-11 "$work/out/colour.csv") <(cut -d, -f6-11 "$work/out/$variant.csv") ||
      fail "$variant poses differ from colour's"
  done
  # No CSV for inputs that gave no frame; no temporary file left.
  for name in missing not_a_video zero_bytes empty_folder; do
    [ ! -e "$work/out/$name.csv" ] || fail "$name.csv written for an input without frames"
    [ -s "$work/out/$name.result.csv" ] || fail "$name.result.csv missing"
  done
  leftovers=$(find "$work/out" -name '.*' -type f | wc -l)
  [ "$leftovers" = 0 ] || fail "temporary files left: $(find "$work/out" -name '.*' -type f)"

  # Errors of the whole batch: status and message, nothing tracked.
  check() {  # check STATUS REGEX ARGS...
    local want=$1 regex=$2; shift 2
    out=$("$track" "$@" 2>&1); got=$?
    [ "$got" = "$want" ] || fail "'$*': status $got, expected $want: $out"
    echo "$out" | grep -Eq -- "$regex" || fail "'$*': '$out' does not match '$regex'"
  }
  touch "$work/a_file"
  check 1 "cannot create the output folder" --video="$work/src/lenna_yrot_normal.avi" --out_dir="$work/a_file/out"
  check 2 "--max_frames must be >= 0, got -5" --video=x.avi --out_dir="$work/o" --max_frames=-5
  check 2 "grid_step_px must be in 1..200, got 0" --video=x.avi --out_dir="$work/o" --grid_step_px=0
  check 2 "--jobs must be in 0..256, got -1" --video=x.avi --out_dir="$work/o" --jobs=-1
  check 2 "--shard=3/2: use K/N" --video=x.avi --out_dir="$work/o" --shard=3/2
  check 2 "several inputs need --out_dir" --video=a.avi --video=b.avi --out_csv=x.csv
  check 1 "empty_folder: no videos in the folder" --input_dir="$work/in/empty_folder" --out_dir="$work/o"
  check 1 "nothing.txt: cannot read the list" --input_list="$work/nothing.txt" --out_dir="$work/o"
  mkdir -p "$work/bad_data/models"
  head -c 300 "$(dirname "$0")/../../../shared/data/models/candide3.wfm" >"$work/bad_data/models/candide3.wfm" 2>/dev/null ||
    echo "# not a model" >"$work/bad_data/models/candide3.wfm"
  check 1 "candide3.wfm" --video="$work/src/lenna_yrot_normal.avi" --out_dir="$work/o" --data_dir="$work/bad_data"
  # A time limit stops the input that runs over it (status 4), not the batch.
  "$track" --video="$work/in/long.avi" --images="$work/in/one_pixel" --out_dir="$work/timeout" --jobs=2 \
    --input_timeout_s=1 >"$work/timeout.txt" 2>&1
  [ "$(summary_field long 2 "$work/timeout/summary.csv")" = 4 ] || fail "the long input was not stopped"
  summary_field long 12 "$work/timeout/summary.csv" | grep -q "stopped after 1 s" ||
    fail "the stopped input's message does not say why"
  [ "$(summary_field one_pixel 2 "$work/timeout/summary.csv")" = 3 ] || fail "the other input was not tracked"
  [ ! -e "$work/timeout/long.csv" ] || fail "a stopped input left a CSV"
  [ "$(find "$work/timeout" -name '.*' -type f | wc -l)" = 0 ] || fail "a stopped input left temporary files"
  check 2 "--input_timeout_s must be >= 0, got -1" --video=x.avi --out_dir="$work/o" --input_timeout_s=-1
  mkdir -p "$work/no_model"
  check 1 "model was not found: looked for .*no_model/models/candide3.wfm" \
    --video="$work/src/lenna_yrot_normal.avi" --out_dir="$work/o" --data_dir="$work/no_model"
  [ ! -e "$work/o" ] || fail "a failed batch created its output folder"
  echo "batch_test bad_inputs: passed"
  ;;

kill_and_resume)
  inputs=(--video="$work/src/lenna_yrot_normal.avi" --video="$work/src/takeo_xrot_normal.avi"
          --video="$work/in/truncated.avi" --images="$work/in/colour" --images="$work/in/grey")
  printf '%s\n' "$work/src/lenna_yrot_normal.avi" "$work/src/takeo_xrot_normal.avi" "$work/in/truncated.avi" \
    "$work/in/colour" "$work/in/grey" "$work/in/sixteen_bit" >"$work/list.txt"
  "$track" --input_list="$work/list.txt" --out_dir="$work/reference" --jobs=1 >/dev/null 2>&1
  [ "$(ls "$work/reference"/*.result.csv | wc -l)" = 6 ] || fail "the uninterrupted run did not finish"
  "$track" --input_list="$work/list.txt" --out_dir="$work/killed" --jobs=1 >"$work/killed.txt" 2>&1 &
  batch=$!
  for _ in $(seq 1 600); do
    [ "$(ls "$work/killed"/*.result.csv 2>/dev/null | wc -l)" -ge 2 ] && break
    sleep 0.02
  done
  kill -9 "$batch"
  wait "$batch" 2>/dev/null
  sleep 0.3  # The running child gets SIGTERM from the kernel (PR_SET_PDEATHSIG).
  complete=$(ls "$work/killed"/*.result.csv | wc -l)
  [ "$complete" -lt 6 ] || fail "the batch finished before it was killed"
  echo "killed with $complete of 6 inputs complete"
  for csv in "$work/killed"/*.csv; do
    case $csv in *.result.csv|*/summary.csv) continue ;; esac
    cmp -s "$csv" "$work/reference/$(basename "$csv")" || fail "$(basename "$csv") after the kill is not complete"
  done
  "$track" --input_list="$work/list.txt" --out_dir="$work/killed" --jobs=2 --resume >"$work/resumed.txt" 2>&1
  status=$?
  cat "$work/resumed.txt"
  [ "$status" = 1 ] || fail "resumed batch status $status, expected 1 (the truncated video)"
  grep -Eq "6 inputs \(([1-5]) skipped as complete\)" "$work/resumed.txt" || fail "the resume skipped no input"
  for csv in "$work/reference"/*.csv; do
    name=$(basename "$csv")
    [ "$name" = summary.csv ] && continue
    case $name in *.result.csv) continue ;; esac
    cmp -s "$csv" "$work/killed/$name" || fail "$name differs from the uninterrupted run's"
  done
  diff <(cut -d, -f1-7 "$work/reference/summary.csv") <(cut -d, -f1-7 "$work/killed/summary.csv") ||
    fail "the summaries differ"
  leftovers=$(find "$work/killed" -name '.*' -type f | wc -l)
  [ "$leftovers" = 0 ] || fail "temporary files left after the resume"

  # A child killed (as by the kernel's out-of-memory killer) costs its input
  # alone: status 4, the batch goes on, and --resume tracks it again.
  "$track" --input_list="$work/list.txt" --out_dir="$work/child" --jobs=1 >"$work/child.txt" 2>&1 &
  batch=$!
  child=""
  for _ in $(seq 1 600); do
    child=$(pgrep -P "$batch" | head -1)
    [ -n "$child" ] && break
    sleep 0.01
  done
  [ -n "$child" ] || fail "no child process seen"
  kill -9 "$child"
  wait "$batch"
  cat "$work/child.txt"
  crashed=$(grep -c ',4,crashed,' "$work/child/summary.csv")
  [ "$crashed" = 1 ] || fail "$crashed inputs recorded as crashed, expected 1"
  grep -q 'died of signal 9' "$work/child/summary.csv" || fail "the crash's message does not name the signal"
  [ "$(grep -c ',0,ok,' "$work/child/summary.csv")" = 4 ] || fail "the other inputs were not tracked"
  "$track" --input_list="$work/list.txt" --out_dir="$work/child" --jobs=1 --resume >"$work/child2.txt" 2>&1
  grep -q "6 inputs (5 skipped as complete)" "$work/child2.txt" || fail "the resume did not redo just the crashed input"
  for csv in "$work/reference"/*.csv; do
    name=$(basename "$csv")
    case $name in summary.csv|*.result.csv) continue ;; esac
    cmp -s "$csv" "$work/child/$name" || fail "$name differs after the crash and resume"
  done

  # Other settings: nothing is complete for them, every input is tracked again.
  "$track" --input_list="$work/list.txt" --out_dir="$work/child" --jobs=2 --resume --max_frames=5 \
    >"$work/child3.txt" 2>&1 || true
  grep -q "6 inputs (0 skipped as complete)" "$work/child3.txt" || fail "a resume with other settings skipped inputs"
  grep -q "tracked before with other settings, tracking it again" "$work/child3.txt" ||
    fail "a resume with other settings did not say why it tracks again"
  echo "batch_test kill_and_resume: passed"
  ;;
*) fail "unknown mode $mode" ;;
esac
