// facetrack-track: tracks the head (and the eyebrows, optionally the mouth)
// in a video, a folder of images or a camera, and writes the pose per frame
// as a CSV in OpenFace's column names (docs/conventions.md), optionally with
// an overlay video. With --out_dir it tracks a batch of inputs, in parallel,
// resumably, and in shards for a cluster.
//
//   facetrack-track --video=clip.mp4 --out_csv=clip.csv --overlay=clip_overlay.avi
//   facetrack-track --images=frames/ --out_csv=frames.csv --no_optical_flow
//   facetrack-track --video=a.mp4 --video=b.mp4 --input_dir=study/ --out_dir=out --jobs=2 --resume
//   facetrack-track --input_list=study.txt --out_dir=out --shard=$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT
//
// Exit status, one input: 0 done, 1 bad input (unreadable, empty or truncated
// input, an unwritable output), 2 bad flags, 3 read but no frame tracked (no
// face). A batch: 0 when every input ended 0, 1 otherwise (out_dir/summary.csv
// has each input's status and message), 2 bad flags.

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gflags/gflags.h>
#include <glog/logging.h>
#include <opencv2/core.hpp>

#include <facetrack/core/wfm_parser.h>
#include <facetrack/tools/common/cli.h>
#include <facetrack/tools/common/data_flags.h>
#include <facetrack/tools/track/batch.h>
#include <facetrack/tools/track/pipeline_flags.h>
#include <facetrack/tools/track/track_one.h>

DEFINE_string(video, "", "Input video file. Repeat the flag for a batch (with --out_dir).");
DEFINE_string(images, "", "Input folder of images (png, jpg, ppm, bmp, tif), in name order: one sequence.");
DEFINE_int32(camera, -1, "Input camera index (>= 0).");
DEFINE_string(input_dir, "", "Batch: every video in this folder (.avi, .mp4, .mov, .mkv, ...), in name order.");
DEFINE_string(input_list, "",
              "Batch: a file naming one input a line (a video, or a folder of images); # starts a comment; relative "
              "paths are taken from the list's folder.");
DEFINE_string(out_csv, "", "Output CSV of a single input.");
DEFINE_string(out_dir, "",
              "Batch output folder: <name>.csv, <name>.log, <name>.result.csv per input, and summary.csv.");
DEFINE_int32(jobs, 0, "Batch: inputs tracked at once, each in its own process (0: the number of cores).");
DEFINE_bool(resume, false, "Batch: skip the inputs a previous run completed (those with a <name>.result.csv).");
DEFINE_string(shard, "0/1", "Batch: K/N takes inputs K, K+N, K+2N, ... of the whole list (K from 0).");
DEFINE_int32(input_timeout_s, 0,
             "Batch: stop an input's tracking after this many seconds (status 4, crashed: a hung decoder costs "
             "that input alone); 0: no limit.");
DEFINE_bool(overlays, false, "Batch: write <name>.overlay.avi per input.");
DEFINE_bool(contact_sheets, false, "Batch: write <name>.sheet.jpg per input.");
DEFINE_string(overlay, "", "Optional overlay video (.avi: MJPG, .mp4: MPEG-4): wireframe, axes, lost frames marked.");
DEFINE_string(contact_sheet, "",
              "Optional JPEG/PNG: 12 overlay frames spread over the input, in a 4 x 3 grid, for a quick look.");
DEFINE_string(replacement_sheet, "",
              "Optional JPEG/PNG (with --drift_check_every): the frames a drift check placed the model again in "
              "(the first 6), each twice: the drifted mesh in red, the new one in green.");
DEFINE_string(mouth_figure, "",
              "Optional PNG (with --mouth): the mouth units over time above a strip of 10 rectified mouths.");
DEFINE_string(eyebrow_figure, "",
              "Optional PNG: the eyebrow units over time above a strip of 10 pairs of brows rectified as the tracker "
              "matches them (a glasses rim painted out).");
DEFINE_int32(max_frames, 0, "Stop after this many frames (0: all).");
DEFINE_double(fps, 0.0,
              "Frames per second of the input, for the CSV's timestamps and the overlay video (0: the video's own; "
              "25 for --images and for a video that gives none).");
DEFINE_int32(restart_every, 0,
             "Forget the head every N frames, so the next frame re-detects it as after a head loss: to measure "
             "re-detection against the ground truth (0: never).");
DEFINE_string(start_csv, "",
              "Start from the pose of frame 1 in this CSV (the conventions' columns, e.g. a ground truth) instead of "
              "detecting the face: the thesis's protocol of starting from the truth (5.1.1). A batch takes a folder "
              "and reads <name>.csv there per input.");
DEFINE_bool(vertices, false, "Add the projected vertices as x_0..x_112, y_0..y_112.");
DEFINE_bool(landmarks, false,
            "Add the 68 iBUG landmarks, projected from the model's surface, as x_0..x_67, y_0..y_67 (OpenFace's "
            "names and order; docs/landmarks.md).");
DEFINE_bool(timings, false,
            "Print per-stage milliseconds per frame (median, 90th percentile, max), as the thesis's table 10.");
DEFINE_bool(progress, true, "Print a progress line (frames, fps, time left) on stderr.");
DEFINE_bool(retrack_after_focal, true,
            "Once a focal estimate is trusted (--estimate_focal) or the placement refined "
            "(--focal_placement_rounds), track the video (or the folder of images) again from its first frame "
            "through them, so that no row keeps the prior's pose or the placement's error; false: the rows before "
            "keep them. A camera is never tracked again.");
DEFINE_bool(decode_ahead, true,
            "Decode the next frames on a second thread while tracking, so decoding runs on another core. A batch "
            "does it only with --jobs >= 2: --jobs=1 keeps to one core.");

using facetrack::Fail;
using facetrack::kExitBadFlags;
using facetrack::kExitBadInput;

namespace {

// The flags given that can change a result, as "name=value" lines in name
// order, after the version: not those that choose the inputs, the outputs'
// pictures, the jobs or the progress line, nor glog's and gflags' own.
std::string ResultSettings() {
  static const std::set<std::string> kNotResults = {
      "video",        "images",         "input_dir", "input_list",    "out_dir",
      "out_csv",      "jobs",           "resume",    "shard",         "input_timeout_s",
      "overlays",     "contact_sheets", "overlay",   "contact_sheet", "replacement_sheet",
      "mouth_figure", "eyebrow_figure", "progress",  "decode_ahead",  "timings",
      "camera"};
  std::vector<gflags::CommandLineFlagInfo> flags;
  gflags::GetAllFlags(&flags);
  std::vector<std::string> lines;
  for (const gflags::CommandLineFlagInfo& f : flags) {
    if (f.is_default || kNotResults.count(f.name) || f.filename.find("gflags") != std::string::npos ||
        f.filename.find("glog") != std::string::npos || f.filename.find("logging") != std::string::npos) {
      continue;
    }
    lines.push_back(f.name + "=" + f.current_value);
  }
  std::sort(lines.begin(), lines.end());
  std::string text = std::string("facetrack ") + gflags::VersionString() + "\n";
  for (const std::string& line : lines) text += line + "\n";
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> videos = facetrack::RepeatedFlagValues(argc, argv, "video");
  if (const int status = facetrack::InitTool(
          "Tracks the head pose in a video.\n"
          "  facetrack-track --video=PATH --out_csv=PATH [--overlay=PATH]\n"
          "  facetrack-track --video=A --video=B | --input_dir=DIR | --input_list=FILE --out_dir=DIR [--jobs=N] "
          "[--resume] [--shard=K/N]",
          &argc, &argv)) {
    return status;
  }
  std::string error;
  const bool batch = !FLAGS_out_dir.empty();
  if (FLAGS_restart_every < 0)
    return Fail(kExitBadFlags, "--restart_every must be >= 0, got " + std::to_string(FLAGS_restart_every));
  if (FLAGS_max_frames < 0)
    return Fail(kExitBadFlags, "--max_frames must be >= 0, got " + std::to_string(FLAGS_max_frames));
  facetrack::PipelineOptions options;
  if (!facetrack::PipelineOptionsFromFlags(&options, &error)) return Fail(kExitBadFlags, error);
  facetrack::TrackRequest request;
  request.max_frames = FLAGS_max_frames;
  request.fps = FLAGS_fps;
  request.restart_every = FLAGS_restart_every;
  request.retrack_after_focal = FLAGS_retrack_after_focal;
  if (FLAGS_vertices && FLAGS_landmarks) {
    return Fail(kExitBadFlags, "--vertices and --landmarks both write x_i, y_i columns: give one of them");
  }
  request.points = FLAGS_landmarks  ? facetrack::TrackRequest::Points::kLandmarks
                   : FLAGS_vertices ? facetrack::TrackRequest::Points::kVertices
                                    : facetrack::TrackRequest::Points::kNone;
  request.au_names = facetrack::TrackedUnitsFromFlags();

  facetrack::BatchOptions batch_options;
  if (batch) {
    if (!FLAGS_out_csv.empty() || !FLAGS_overlay.empty() || !FLAGS_contact_sheet.empty() ||
        !FLAGS_replacement_sheet.empty() || !FLAGS_mouth_figure.empty() || !FLAGS_eyebrow_figure.empty()) {
      return Fail(kExitBadFlags,
                  "--out_dir names the outputs itself: leave out --out_csv, --overlay, --contact_sheet and the "
                  "figures (use --overlays, --contact_sheets)");
    }
    if (FLAGS_camera >= 0) return Fail(kExitBadFlags, "--camera cannot be part of a batch");
    if (videos.empty() && FLAGS_images.empty() && FLAGS_input_dir.empty() && FLAGS_input_list.empty()) {
      return Fail(kExitBadFlags, "a batch needs inputs: --video (repeated), --images, --input_dir or --input_list");
    }
    if (FLAGS_jobs < 0 || FLAGS_jobs > 256) {
      return Fail(kExitBadFlags, "--jobs must be in 0..256, got " + std::to_string(FLAGS_jobs));
    }
    if (!FLAGS_start_csv.empty() && !std::filesystem::is_directory(FLAGS_start_csv)) {
      return Fail(kExitBadFlags, "--start_csv in a batch must be a folder of <name>.csv: " + FLAGS_start_csv);
    }
    batch_options.start_csv_dir = FLAGS_start_csv;
    if (FLAGS_input_timeout_s < 0) {
      return Fail(kExitBadFlags, "--input_timeout_s must be >= 0, got " + std::to_string(FLAGS_input_timeout_s));
    }
    if (!facetrack::ParseShard(FLAGS_shard, &batch_options.shard_k, &batch_options.shard_n, &error)) {
      return Fail(kExitBadFlags, error);
    }
  } else {
    if (!FLAGS_input_dir.empty() || !FLAGS_input_list.empty() || videos.size() > 1) {
      return Fail(kExitBadFlags, "several inputs need --out_dir (one CSV per input)");
    }
    if (!FLAGS_video.empty() + !FLAGS_images.empty() + (FLAGS_camera >= 0) != 1) {
      return Fail(kExitBadFlags, "give exactly one input: --video, --images or --camera");
    }
    if (FLAGS_out_csv.empty()) return Fail(kExitBadFlags, "--out_csv is required (or --out_dir for a batch)");
    if (!FLAGS_mouth_figure.empty() && !options.use_mouth) return Fail(kExitBadFlags, "--mouth_figure needs --mouth");
    if (!FLAGS_eyebrow_figure.empty() && !options.use_eyebrows) {
      return Fail(kExitBadFlags, "--eyebrow_figure needs the eyebrows (--eyebrows)");
    }
    if (!FLAGS_overlay.empty()) {
      const std::string ext = std::filesystem::path(FLAGS_overlay).extension().string();
      if (ext != ".avi" && ext != ".mp4") return Fail(kExitBadFlags, "--overlay must end in .avi or .mp4");
    }
  }

  if (!(FLAGS_fps >= 0.0 && FLAGS_fps <= 1000.0)) {
    return Fail(kExitBadFlags, "--fps must be in 0..1000 frames per second, got " + std::to_string(FLAGS_fps));
  }
  facetrack::DataPaths data;
  if (!facetrack::DataPathsFromFlags(&data, &error)) return Fail(kExitBadInput, error);
  facetrack::CandideModel model;
  if (!facetrack::LoadWfm(data.model, &model, &error)) return Fail(kExitBadInput, error);
  facetrack::Pipeline pipeline(model, options);
  if (!pipeline.Init(&error)) return Fail(kExitBadInput, error);

  if (batch) {
    std::vector<facetrack::BatchInput> inputs;
    if (!FLAGS_images.empty()) {
      facetrack::BatchInput in;
      in.input.kind = facetrack::InputSpec::Kind::kImages;
      in.input.path = FLAGS_images;
      inputs.push_back(in);
    }
    if (!facetrack::CollectInputs(videos, FLAGS_input_dir, FLAGS_input_list, &inputs, &error)) {
      return Fail(kExitBadInput, error);
    }
    facetrack::NameOutputs(&inputs);
    batch_options.out_dir = FLAGS_out_dir;
    batch_options.jobs =
        FLAGS_jobs > 0 ? FLAGS_jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    batch_options.resume = FLAGS_resume;
    batch_options.overlays = FLAGS_overlays;
    batch_options.contact_sheets = FLAGS_contact_sheets;
    batch_options.input_timeout_s = FLAGS_input_timeout_s;
    batch_options.settings = ResultSettings();
    request.decode_ahead = FLAGS_decode_ahead && batch_options.jobs >= 2;
    batch_options.base = request;
    // One core per input: OpenCV's own threads would only compete with the
    // other jobs. (FFmpeg's decoder keeps its threads: OpenCV 4.6 has no
    // way to set them, so --jobs=1 gets some help from a second core.)
    cv::setNumThreads(0);
    return facetrack::RunBatch(&pipeline, inputs, batch_options);
  }

  if (!FLAGS_video.empty()) {
    request.input.kind = facetrack::InputSpec::Kind::kVideo;
    request.input.path = FLAGS_video;
  } else if (!FLAGS_images.empty()) {
    request.input.kind = facetrack::InputSpec::Kind::kImages;
    request.input.path = FLAGS_images;
  } else {
    request.input.kind = facetrack::InputSpec::Kind::kCamera;
    request.input.camera = FLAGS_camera;
  }
  request.out_csv = FLAGS_out_csv;
  request.start_csv = FLAGS_start_csv;
  request.overlay = FLAGS_overlay;
  request.contact_sheet = FLAGS_contact_sheet;
  request.replacement_sheet = FLAGS_replacement_sheet;
  request.mouth_figure = FLAGS_mouth_figure;
  request.eyebrow_figure = FLAGS_eyebrow_figure;
  request.progress = FLAGS_progress;
  request.decode_ahead = FLAGS_decode_ahead;
  const facetrack::TrackReport report = facetrack::TrackOne(&pipeline, request);
  if (report.csv_written) std::printf("%s\n", facetrack::SummaryLine(request, report).c_str());
  if (FLAGS_timings && report.frames > 0) std::printf("\n%s", report.stages.Markdown().c_str());
  if (report.status != facetrack::kInputOk) return Fail(report.status, report.message);
  return 0;
}
