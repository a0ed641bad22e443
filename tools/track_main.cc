// facetrack-track: tracks the head in a video, a folder of images or a camera
// and writes the pose per frame as a CSV in OpenFace's column names
// (docs/conventions.md), optionally with an overlay video.
//
//   facetrack-track --video=clip.mp4 --out_csv=clip.csv --overlay=clip_overlay.avi
//   facetrack-track --images=frames/ --out_csv=frames.csv --no_optical_flow
//
// Exit status: 0 done, 1 bad input (unreadable, empty or truncated input, an
// unwritable output), 2 bad flags, 3 read but no frame tracked (no face).

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <gflags/gflags.h>
#include <glog/logging.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/wfm_parser.h"
#include "tools/common/cli.h"
#include "tools/common/csv.h"
#include "tools/common/data_flags.h"
#include "tools/common/draw.h"
#include "trackers/pipeline.h"

DEFINE_string(video, "", "Input video file.");
DEFINE_string(images, "", "Input folder of images (png, jpg, ppm, bmp, tif), in name order.");
DEFINE_int32(camera, -1, "Input camera index (>= 0).");
DEFINE_string(out_csv, "", "Output CSV (required).");
DEFINE_string(overlay, "", "Optional overlay video (.avi: MJPG, .mp4: MPEG-4): wireframe, axes, lost frames marked.");
DEFINE_string(contact_sheet, "",
              "Optional JPEG/PNG: 12 overlay frames spread over the input, in a 4 x 3 grid, for a quick look.");
DEFINE_int32(max_frames, 0, "Stop after this many frames (0: all).");
DEFINE_bool(vertices, false, "Add the projected vertices as x_0..x_112, y_0..y_112.");
DEFINE_bool(timings, false,
            "Print per-stage milliseconds per frame (median, 90th percentile, max), as the thesis's table 10.");
DEFINE_bool(progress, true, "Print a progress line (frames, fps, time left) on stderr.");
// Stage options (trackers/pipeline.h and the stage headers say what each means).
DEFINE_bool(optical_flow, true, "Run the optical-flow pre-estimation (false: the table 6/7 ablation).");
DEFINE_bool(template_refinement, true, "Run the template refinement.");
DEFINE_bool(eyebrows, true, "Track the eyebrows (the au_raise_* columns).");
DEFINE_bool(mouth, false,
            "Track the mouth (the four mouth au_* columns). Experimental: docs/feature_tracking.md says how well.");
DEFINE_bool(rigid_template, false,
            "Leave the parts the tracked expressions move out of the head template (default: the whole face, "
            "deformed by the tracked units).");
DEFINE_bool(flow_outliers, true, "Remove optical-flow outliers (eq. 23).");
DEFINE_bool(template_outliers, true, "Remove template outliers (eq. 33-35).");
DEFINE_string(template_normalization, "start",
              "Template residual normalisation: start (this frame at the start pose, with a contrast gain) or previous "
              "(the thesis's eq. 30: the previous fitted frame).");
DEFINE_string(flow_residual, "per_point", "Registration residual: summed (eq. 20), per_point, or cauchy.");
DEFINE_int32(grid_step_px, 8, "Template grid step, pixels at the initial scale.");
DEFINE_int32(flow_window_px, 15, "Lucas-Kanade window, pixels (odd).");
DEFINE_int32(flow_levels, 3, "Lucas-Kanade pyramid levels.");
DEFINE_int32(flow_iterations, 10, "Pre-estimation iterations (table 1: 10).");
DEFINE_int32(template_iterations, 10, "Template iterations (table 1: 10).");
DEFINE_double(max_template_error, 0.6, "ZSSD-N above which a frame is not acceptable (4.2.4).");
DEFINE_double(reproject_motion_px, 10.0, "4.2.4 d: re-project the flow points below this motion.");
DEFINE_double(reproject_sigma_px2, 100.0, "4.2.4 c: ... or above this spread of the flow distances.");
DEFINE_double(outlier_sigma, 1.0, "eq. 33: template outlier threshold in sigmas.");
DEFINE_double(flow_outlier_c, 2.0, "eq. 23: c.");
DEFINE_int32(min_face_px, 48, "Smallest face the detector looks for, pixels.");
DEFINE_double(focal_px, 0.0,
              "Camera focal length, pixels: 0 fits the thesis's weak perspective; a pinhole otherwise (about the frame "
              "width for a webcam).");

using facetrack::Fail;
using facetrack::kExitBadFlags;
using facetrack::kExitBadInput;

namespace {

constexpr int kExitNoFace = 3;

// Milliseconds per frame of each stage, over the tracking frames and apart
// over the frames that ran the detector.
struct StageTimings {
  std::vector<double> convert, flow_lk, flow_fit, templ, mouth, eyebrows, total, detect_total;
  void Add(const facetrack::FrameResult& r) {
    if (r.timings.detect_ms > 0.0) {
      detect_total.push_back(r.timings.total_ms);
      return;
    }
    convert.push_back(r.timings.convert_ms);
    flow_lk.push_back(r.timings.flow_lk_ms);
    flow_fit.push_back(r.timings.flow_fit_ms);
    templ.push_back(r.timings.template_ms);
    mouth.push_back(r.timings.mouth_ms);
    eyebrows.push_back(r.timings.eyebrows_ms);
    total.push_back(r.timings.total_ms);
  }
  static std::string Stats(std::vector<double> v) {
    if (v.empty()) return "- | - | -";
    std::sort(v.begin(), v.end());
    char text[96];
    std::snprintf(text, sizeof(text), "%.3f | %.3f | %.3f", v[v.size() / 2], v[std::min(v.size() - 1, v.size() * 9 / 10)],
                  v.back());
    return text;
  }
  void Print() const {
    std::printf("\n| stage (ms per frame) | median | p90 | max |\n|---|---|---|---|\n");
    std::printf("| grey, smoothing, pyramid | %s |\n", Stats(convert).c_str());
    std::printf("| optical flow: Lucas-Kanade | %s |\n", Stats(flow_lk).c_str());
    std::printf("| optical flow: pose fit | %s |\n", Stats(flow_fit).c_str());
    std::printf("| template refinement | %s |\n", Stats(templ).c_str());
    std::printf("| mouth | %s |\n", Stats(mouth).c_str());
    std::printf("| eyebrows (both) | %s |\n", Stats(eyebrows).c_str());
    std::printf("| total (%zu frames) | %s |\n", total.size(), Stats(total).c_str());
    std::printf("| frames that ran the detector (%zu) | %s |\n", detect_total.size(), Stats(detect_total).c_str());
  }
};

bool OptionsFromFlags(facetrack::PipelineOptions* options, std::string* error) {
  options->use_optical_flow = FLAGS_optical_flow;
  options->use_template = FLAGS_template_refinement;
  options->use_eyebrows = FLAGS_eyebrows;
  options->use_mouth = FLAGS_mouth;
  options->rigid_template = FLAGS_rigid_template;
  options->flow.remove_outliers = FLAGS_flow_outliers;
  options->templ.remove_outliers = FLAGS_template_outliers;
  if (FLAGS_flow_residual == "summed") {
    options->flow.residual = facetrack::RegistrationResidual::kSummedDistance;
  } else if (FLAGS_flow_residual == "per_point") {
    options->flow.residual = facetrack::RegistrationResidual::kPerPoint;
  } else if (FLAGS_flow_residual == "cauchy") {
    options->flow.residual = facetrack::RegistrationResidual::kPerPointCauchy;
  } else {
    *error = "--flow_residual=" + FLAGS_flow_residual + ": use summed, per_point or cauchy";
    return false;
  }
  if (FLAGS_template_normalization == "start") {
    options->templ.normalization = facetrack::TemplateTrackerOptions::Normalization::kStartPose;
  } else if (FLAGS_template_normalization == "previous") {
    options->templ.normalization = facetrack::TemplateTrackerOptions::Normalization::kPreviousFrame;
  } else {
    *error = "--template_normalization=" + FLAGS_template_normalization + ": use start or previous";
    return false;
  }
  options->templ.grid.grid_step_px = FLAGS_grid_step_px;
  options->flow.window_px = FLAGS_flow_window_px;
  options->flow.pyramid_levels = FLAGS_flow_levels;
  options->flow.solve.max_iterations = FLAGS_flow_iterations;
  options->templ.solve.max_iterations = FLAGS_template_iterations;
  options->max_template_error = FLAGS_max_template_error;
  options->reproject_motion_px = FLAGS_reproject_motion_px;
  options->reproject_sigma_px2 = FLAGS_reproject_sigma_px2;
  options->templ.outlier_sigma = FLAGS_outlier_sigma;
  options->flow.outlier_c = FLAGS_flow_outlier_c;
  options->init.min_face_px = FLAGS_min_face_px;
  options->focal_px = FLAGS_focal_px;
  return options->Check(error);
}

// The input: a video, a camera, or a sorted folder of images.
class FrameSource {
 public:
  // Exactly one of --video, --images, --camera (checked with the flags).
  bool Open(std::string* error) {
    if (!FLAGS_images.empty()) {
      name_ = FLAGS_images;
      std::error_code ec;
      if (!std::filesystem::is_directory(FLAGS_images, ec)) {
        *error = FLAGS_images + ": not a folder";
        return false;
      }
      for (const auto& entry : std::filesystem::directory_iterator(FLAGS_images, ec)) {
        std::string ext = entry.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
        if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".ppm" || ext == ".pgm" || ext == ".bmp" ||
            ext == ".tif" || ext == ".tiff") {
          files_.push_back(entry.path().string());
        }
      }
      std::sort(files_.begin(), files_.end());
      if (files_.empty()) {
        *error = FLAGS_images + ": no images in the folder";
        return false;
      }
      fps_ = 25.0;
      expected_ = static_cast<int>(files_.size());
      return true;
    }
    if (!FLAGS_video.empty()) {
      name_ = FLAGS_video;
      if (!std::filesystem::is_regular_file(FLAGS_video)) {
        *error = FLAGS_video + ": no such file";
        return false;
      }
      if (std::filesystem::file_size(FLAGS_video) == 0) {
        *error = FLAGS_video + ": the file is empty";
        return false;
      }
      capture_.open(FLAGS_video);
    } else {
      name_ = "camera " + std::to_string(FLAGS_camera);
      capture_.open(FLAGS_camera);
    }
    if (!capture_.isOpened()) {
      *error = name_ + ": cannot open as a video (not a video, or a format OpenCV's FFmpeg cannot read)";
      return false;
    }
    fps_ = capture_.get(cv::CAP_PROP_FPS);
    if (!(fps_ > 0.0 && fps_ < 1000.0)) fps_ = 25.0;
    expected_ = FLAGS_camera >= 0 ? 0 : static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_COUNT));
    return true;
  }

  bool Read(cv::Mat* frame, std::string* error) {
    if (!files_.empty()) {
      if (next_ >= files_.size()) return false;
      const std::string& path = files_[next_++];
      *frame = cv::imread(path, cv::IMREAD_UNCHANGED);
      if (frame->empty()) {
        *error = path + ": cannot read the image";
        return false;
      }
      return true;
    }
    return capture_.read(*frame) && !frame->empty();
  }

  const std::string& name() const { return name_; }
  double fps() const { return fps_; }
  int expected() const { return expected_; }  // 0 when unknown.

 private:
  std::string name_;
  cv::VideoCapture capture_;
  std::vector<std::string> files_;
  size_t next_ = 0;
  double fps_ = 25.0;
  int expected_ = 0;
};

void DrawOverlay(const facetrack::Pipeline& pipeline, const facetrack::FrameResult& r, cv::Mat* canvas) {
  if (r.success) {
    facetrack::DrawWireframe(pipeline.shape(), pipeline.model().triangles, r.pose, pipeline.focal_px(),
                             r.initialized ? cv::Scalar(255, 200, 0) : cv::Scalar(60, 230, 60), true, canvas);
    facetrack::DrawPoseAxes(r.pose, pipeline.focal_px(), 0.4, canvas);
  } else {
    cv::rectangle(*canvas, cv::Rect(0, 0, canvas->cols, canvas->rows), cv::Scalar(0, 0, 255), 6);
    cv::putText(*canvas, "LOST", cv::Point(12, 40), cv::FONT_HERSHEY_SIMPLEX, 1.2, cv::Scalar(0, 0, 255), 2,
                cv::LINE_AA);
  }
  char text[128];
  std::snprintf(text, sizeof(text), "frame %d  conf %.2f  %.1f ms%s", r.frame, r.confidence, r.timings.total_ms,
                r.initialized ? "  (detected)" : "");
  cv::putText(*canvas, text, cv::Point(10, canvas->rows - 12), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3,
              cv::LINE_AA);
  cv::putText(*canvas, text, cv::Point(10, canvas->rows - 12), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255),
              1, cv::LINE_AA);
}

}  // namespace

int main(int argc, char** argv) {
  if (const int status = facetrack::InitTool(
          "Tracks the head pose in a video.\n  facetrack-track --video=PATH --out_csv=PATH [--overlay=PATH]", &argc,
          &argv)) {
    return status;
  }
  std::string error;
  if (!FLAGS_video.empty() + !FLAGS_images.empty() + (FLAGS_camera >= 0) != 1) {
    return Fail(kExitBadFlags, "give exactly one input: --video, --images or --camera");
  }
  if (FLAGS_out_csv.empty()) return Fail(kExitBadFlags, "--out_csv is required");
  if (FLAGS_max_frames < 0)
    return Fail(kExitBadFlags, "--max_frames must be >= 0, got " + std::to_string(FLAGS_max_frames));
  facetrack::PipelineOptions options;
  if (!OptionsFromFlags(&options, &error)) return Fail(kExitBadFlags, error);
  if (!FLAGS_overlay.empty()) {
    const std::string ext = std::filesystem::path(FLAGS_overlay).extension().string();
    if (ext != ".avi" && ext != ".mp4") return Fail(kExitBadFlags, "--overlay must end in .avi or .mp4");
  }

  facetrack::DataPaths data;
  if (!facetrack::DataPathsFromFlags(&data, &error)) return Fail(kExitBadInput, error);
  facetrack::CandideModel model;
  if (!facetrack::LoadWfm(data.model, &model, &error)) return Fail(kExitBadInput, error);
  facetrack::Pipeline pipeline(model, options);
  if (!pipeline.Init(&error)) return Fail(kExitBadInput, error);

  FrameSource source;
  if (!source.Open(&error)) return Fail(kExitBadInput, error);
  // The columns of the units tracked, in the conventions' order.
  std::vector<std::string> au_names;
  for (const std::string& name : facetrack::TrackedAnimationUnits()) {
    const bool eyebrow = name.find("eyebrow") != std::string::npos;
    if (eyebrow ? FLAGS_eyebrows : FLAGS_mouth) au_names.push_back(name);
  }
  std::vector<int> au_index;
  for (const std::string& name : au_names) au_index.push_back(model.FindAnimationUnit(name));
  facetrack::TrackingCsvWriter csv(FLAGS_out_csv, au_names, false, FLAGS_vertices ? model.NumVertices() : 0);
  if (!csv.Open(&error)) return Fail(kExitBadInput, error);
  cv::VideoWriter overlay;
  const std::string overlay_temp = FLAGS_overlay.empty() ? "" : facetrack::TempPathFor(FLAGS_overlay);

  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto last_progress = start;
  std::vector<double> track_ms;
  StageTimings stages;
  double decode_ms = 0.0;
  int frames = 0, tracked = 0, losses = 0, detections = 0, template_points = 0;
  cv::Size size;
  std::string read_error;
  constexpr int kSheetTiles = 12;
  std::vector<cv::Mat> sheet;
  const bool tty = isatty(2);
  while (FLAGS_max_frames == 0 || frames < FLAGS_max_frames) {
    const auto t_read = Clock::now();
    cv::Mat frame;
    if (!source.Read(&frame, &read_error)) break;
    decode_ms += std::chrono::duration<double, std::milli>(Clock::now() - t_read).count();
    if (frames == 0) size = frame.size();
    const facetrack::FrameResult r = pipeline.Track(frame);
    ++frames;
    track_ms.push_back(r.timings.total_ms);
    stages.Add(r);
    tracked += r.success;
    losses += r.lost;
    detections += r.initialized;
    if (r.initialized) template_points = r.template_points;

    facetrack::TrackingRow row;
    row.frame = frames;
    row.timestamp_s = (frames - 1) / source.fps();
    row.confidence = r.confidence;
    row.success = r.success;
    row.pose = r.pose;
    for (int index : au_index) row.aus.push_back(pipeline.animation()[index]);
    if (FLAGS_vertices && r.success) {
      const facetrack::PoseCamera<double> camera(r.pose.data(), pipeline.focal_px());
      for (int i = 0; i < model.NumVertices(); ++i) row.vertices_px.push_back(camera.Project(pipeline.shape().col(i)));
    }
    csv.Write(row);

    const int sheet_every = std::max(1, (FLAGS_max_frames > 0 ? FLAGS_max_frames : source.expected()) / kSheetTiles);
    const bool sheet_frame = !FLAGS_contact_sheet.empty() && (frames - 1) % sheet_every == sheet_every / 2 &&
                             static_cast<int>(sheet.size()) < kSheetTiles;
    if (!FLAGS_overlay.empty() || sheet_frame) {
      // One drawing serves the overlay video and the contact sheet; frames
      // of another size than the first are skipped (the tracker restarts).
      cv::Mat canvas = facetrack::ToBgr8(frame);
      if (canvas.size() == size) {
        DrawOverlay(pipeline, r, &canvas);
        if (sheet_frame) {
          cv::Mat tile;
          cv::resize(canvas, tile, cv::Size(320, 320 * size.height / size.width), 0, 0, cv::INTER_AREA);
          sheet.push_back(tile);
        }
        if (!FLAGS_overlay.empty()) {
          if (!overlay.isOpened()) {
            const bool avi = std::filesystem::path(FLAGS_overlay).extension() == ".avi";
            const int fourcc =
                avi ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G') : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
            if (!overlay.open(overlay_temp, fourcc, source.fps(), size)) {
              return Fail(kExitBadInput, FLAGS_overlay + ": cannot open the overlay video for writing");
            }
          }
          overlay.write(canvas);
        }
      }
    }
    const auto now = Clock::now();
    const double since = std::chrono::duration<double>(now - last_progress).count();
    if (FLAGS_progress && (since > (tty ? 0.5 : 10.0))) {
      last_progress = now;
      const double elapsed = std::chrono::duration<double>(now - start).count();
      const double fps = frames / elapsed;
      char line[160];
      if (source.expected() > 0) {
        const double left = std::max(0, source.expected() - frames) / std::max(fps, 1e-6);
        std::snprintf(line, sizeof(line), "frame %d/%d  %.0f fps  %d:%02d left  tracked %.0f%%", frames,
                      source.expected(), fps, static_cast<int>(left) / 60, static_cast<int>(left) % 60,
                      100.0 * tracked / frames);
      } else {
        std::snprintf(line, sizeof(line), "frame %d  %.0f fps  tracked %.0f%%", frames, fps, 100.0 * tracked / frames);
      }
      std::fprintf(stderr, tty ? "\r%s   " : "%s\n", line);
    }
  }
  if (FLAGS_progress && tty) std::fprintf(stderr, "\n");
  if (overlay.isOpened()) {
    overlay.release();
    if (!facetrack::RenameIntoPlace(overlay_temp, FLAGS_overlay, &error)) return Fail(kExitBadInput, error);
  }
  if (!sheet.empty()) {
    cv::Mat grid(sheet[0].rows * ((sheet.size() + 3) / 4), sheet[0].cols * 4, CV_8UC3, cv::Scalar(32, 32, 32));
    for (size_t i = 0; i < sheet.size(); ++i) {
      sheet[i].copyTo(grid(cv::Rect(static_cast<int>(i % 4) * sheet[0].cols, static_cast<int>(i / 4) * sheet[0].rows,
                                    sheet[0].cols, sheet[0].rows)));
    }
    const std::string temp = facetrack::TempPathFor(FLAGS_contact_sheet);
    if (!cv::imwrite(temp, grid) || !facetrack::RenameIntoPlace(temp, FLAGS_contact_sheet, &error)) {
      return Fail(kExitBadInput, FLAGS_contact_sheet + ": cannot write the contact sheet");
    }
  }
  if (!read_error.empty()) return Fail(kExitBadInput, read_error);
  if (frames == 0) return Fail(kExitBadInput, source.name() + ": no frame could be read (empty or corrupt input)");
  if (!csv.Close(&error)) return Fail(kExitBadInput, error);

  std::vector<double> sorted = track_ms;
  std::sort(sorted.begin(), sorted.end());
  double sum = 0.0;
  for (double v : track_ms) sum += v;
  std::printf(
      "%s: %d frames, tracked %d (%.1f%%), %d head losses, %d detections (template of %d points); tracking %.2f "
      "ms/frame mean, %.2f median; decoding %.2f ms/frame; wrote %s%s%s\n",
      source.name().c_str(), frames, tracked, 100.0 * tracked / frames, losses, detections, template_points,
      sum / frames,
      sorted[sorted.size() / 2], decode_ms / frames, FLAGS_out_csv.c_str(), FLAGS_overlay.empty() ? "" : ", ",
      FLAGS_overlay.c_str());
  if (FLAGS_timings) stages.Print();
  if (source.expected() > 0 && frames < source.expected() - 1 && FLAGS_max_frames == 0) {
    return Fail(kExitBadInput, source.name() + ": the video ended after " + std::to_string(frames) + " of its " +
                                   std::to_string(source.expected()) +
                                   " frames (truncated or corrupt); the CSV holds "
                                   "the frames read");
  }
  if (tracked == 0) return Fail(kExitNoFace, source.name() + ": no face was found in any frame");
  return 0;
}
