#include <facetrack/tools/track/track_one.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <facetrack/core/landmarks.h>
#include <facetrack/tools/common/cli.h>
#include <facetrack/tools/common/csv.h>
#include <facetrack/tools/common/draw.h>
#include <facetrack/tools/eval/plot.h>

namespace facetrack {
namespace {

using Clock = std::chrono::steady_clock;

// Frames decoded ahead with TrackRequest::decode_ahead: enough to even out
// the decoder's uneven frames (key frames cost more), few enough that even
// 8000x6000 frames (144 MB each) stay affordable.
constexpr int kDecodeAheadFrames = 2;

// The wireframe and axes (and the x_i, y_i points of --landmarks), or a red
// frame and LOST; the frame number and confidence below. No timings: the
// overlay of a run is reproducible.
void DrawOverlay(const Pipeline& pipeline, const FrameResult& r, const TrackingRow& row, bool landmarks,
                 cv::Mat* canvas) {
  if (r.has_pose()) {
    DrawWireframe(pipeline.shape(), pipeline.model().triangles, r.pose, pipeline.camera(),
                  r.status == FrameStatus::kPlaced ? cv::Scalar(255, 200, 0) : cv::Scalar(60, 230, 60), true, canvas);
    DrawPoseAxes(r.pose, pipeline.camera(), 0.4, canvas);
    if (landmarks) {
      for (const Eigen::Vector2d& p : row.points_px) {
        cv::circle(*canvas, cv::Point2d(p.x(), p.y()), 2, cv::Scalar(0, 0, 255), cv::FILLED, cv::LINE_AA);
      }
    }
  } else {
    cv::rectangle(*canvas, cv::Rect(0, 0, canvas->cols, canvas->rows), cv::Scalar(0, 0, 255), 6);
    cv::putText(*canvas, "LOST", cv::Point(12, 40), cv::FONT_HERSHEY_SIMPLEX, 1.2, cv::Scalar(0, 0, 255), 2,
                cv::LINE_AA);
  }
  char text[128];
  std::snprintf(text, sizeof(text), "frame %d  conf %.2f%s", r.frame, r.confidence,
                r.status == FrameStatus::kPlaced ? "  (detected)" : "");
  cv::putText(*canvas, text, cv::Point(10, canvas->rows - 12), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3,
              cv::LINE_AA);
  cv::putText(*canvas, text, cv::Point(10, canvas->rows - 12), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255),
              1, cv::LINE_AA);
}

bool WriteContactSheet(const std::vector<cv::Mat>& sheet, const std::string& path, std::string* error) {
  cv::Mat grid(sheet[0].rows * static_cast<int>((sheet.size() + 3) / 4), sheet[0].cols * 4, CV_8UC3,
               cv::Scalar(32, 32, 32));
  for (size_t i = 0; i < sheet.size(); ++i) {
    sheet[i].copyTo(grid(cv::Rect(static_cast<int>(i % 4) * sheet[0].cols, static_cast<int>(i / 4) * sheet[0].rows,
                                  sheet[0].cols, sheet[0].rows)));
  }
  const std::string temp = TempPathFor(path);
  bool written = false;
  try {
    written = cv::imwrite(temp, grid);
  } catch (const cv::Exception&) {
    written = false;
  }
  if (!written) {
    std::remove(temp.c_str());
    *error = path + ": cannot write the contact sheet";
    return false;
  }
  return RenameIntoPlace(temp, path, error);
}

class ProgressLine {
 public:
  explicit ProgressLine(bool enabled) : enabled_(enabled), tty_(isatty(2)), start_(Clock::now()), last_(start_) {}
  ~ProgressLine() {
    if (enabled_ && tty_ && printed_) std::fprintf(stderr, "\n");
  }
  void Update(int frames, int expected, int tracked) {
    if (!enabled_) return;
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_).count() < (tty_ ? 0.5 : 10.0)) return;
    last_ = now;
    printed_ = true;
    const double fps = frames / std::max(1e-6, std::chrono::duration<double>(now - start_).count());
    char line[160];
    if (expected > 0) {
      const double left = std::max(0, expected - frames) / std::max(fps, 1e-6);
      std::snprintf(line, sizeof(line), "frame %d/%d  %.0f fps  %d:%02d left  tracked %.0f%%", frames, expected, fps,
                    static_cast<int>(left) / 60, static_cast<int>(left) % 60, 100.0 * tracked / frames);
    } else {
      std::snprintf(line, sizeof(line), "frame %d  %.0f fps  tracked %.0f%%", frames, fps, 100.0 * tracked / frames);
    }
    std::fprintf(stderr, tty_ ? "\r%s   " : "%s\n", line);
  }
  // Ends the line being overwritten, for a message of its own.
  void Interrupt() {
    if (enabled_ && tty_ && printed_) std::fprintf(stderr, "\n");
    printed_ = false;
  }

 private:
  bool enabled_, tty_, printed_ = false;
  Clock::time_point start_, last_;
};

// The camera of the CSV's pose_T* and pose_R*: the pipeline's pinhole, or
// under weak perspective the pinhole of CameraOptions' defaults (its depth
// is then the one a 53-degree lens would see; docs/camera.md).
Camera PinholeFor(const Camera& camera, const cv::Size& size) {
  return camera.pinhole() ? camera : CameraOptions().Resolve(size.width, size.height);
}

// The x_i, y_i columns' points at the pose: the model's vertices, or the
// 68 landmarks on its surface (projected also where they face away).
void ProjectPoints(const Pipeline& pipeline, const Pose& pose, TrackRequest::Points points,
                   std::vector<Eigen::Vector2d>* out) {
  const PoseCamera<double> view(pose.data(), pipeline.camera());
  const Eigen::Matrix3Xd& shape = pipeline.shape();
  if (points == TrackRequest::Points::kVertices) {
    for (Eigen::Index i = 0; i < shape.cols(); ++i) out->push_back(view.Project(shape.col(i)));
  } else if (points == TrackRequest::Points::kLandmarks) {
    const std::vector<Eigen::Vector2d> landmarks = ProjectIbug68(shape, pipeline.model().triangles, view);
    out->insert(out->end(), landmarks.begin(), landmarks.end());
  }
}

TrackReport Failed(TrackReport report, int status, std::string message) {
  report.status = status;
  report.message = std::move(message);
  return report;
}

}  // namespace

bool ReadStartPose(const std::string& path, Pose* pose, std::string* error) {
  std::vector<TrackingRow> rows;
  if (!ReadTrackingCsv(path, {}, &rows, error)) return false;
  for (const TrackingRow& row : rows) {
    if (row.frame != 1) continue;
    if (!row.success) break;
    if (!(row.pose.scale() > 0.0)) {
      *error = path + ": frame 1 has a scale of " + std::to_string(row.pose.scale()) + ", not a pose to start from";
      return false;
    }
    *pose = row.pose;
    return true;
  }
  *error = path + ": no frame 1 with success = 1, so no pose to start from";
  return false;
}

TrackReport TrackOne(Pipeline* pipeline, const TrackRequest& request) {
  TrackReport report;
  const CandideModel& model = pipeline->model();
  FrameSource source;
  std::string error;
  if (!request.start_csv.empty()) {
    Pose start;
    if (!ReadStartPose(request.start_csv, &start, &error)) return Failed(report, kInputBad, error);
    pipeline->StartAt(start);
  }
  if (!source.Open(request.input, &error)) return Failed(report, kInputBad, error);
  if (request.decode_ahead) source.StartDecodingAhead(kDecodeAheadFrames);
  std::vector<int> au_index;
  for (const std::string& name : request.au_names) au_index.push_back(model.FindAnimationUnit(name));
  const int num_points = request.points == TrackRequest::Points::kVertices    ? model.NumVertices()
                         : request.points == TrackRequest::Points::kLandmarks ? 68
                                                                              : 0;
  TrackingCsvWriter csv(request.out_csv, request.au_names, false, true, num_points);
  if (!csv.Open(&error)) return Failed(report, kInputBad, error);
  cv::VideoWriter overlay;
  const std::string overlay_temp = request.overlay.empty() ? "" : TempPathFor(request.overlay);
  // Removes a half-written overlay on every early return.
  struct TempGuard {
    cv::VideoWriter* writer;
    std::string path;
    ~TempGuard() {
      if (writer->isOpened()) writer->release();
      if (!path.empty()) std::remove(path.c_str());
    }
  } overlay_guard{&overlay, overlay_temp};

  std::vector<double> track_ms;
  std::vector<TrackingRow> mouth_rows;          // For the mouth figure: the mouth units per frame,
  std::vector<std::pair<int, cv::Mat>> mouths;  // and the neutral rectified mouth at 10 frames.
  std::vector<std::string> mouth_units;
  std::vector<int> mouth_columns;
  for (size_t k = 0; k < request.au_names.size(); ++k) {
    if (request.au_names[k].find("eyebrow") == std::string::npos) {
      mouth_units.push_back(request.au_names[k]);
      mouth_columns.push_back(static_cast<int>(k));
    }
  }
  cv::Size size;
  std::string read_error;
  constexpr int kSheetTiles = 12;
  std::vector<cv::Mat> sheet;
  ProgressLine progress(request.progress);
  // The frames this run will track: --max_frames where it stops first.
  const int planned = request.max_frames > 0 && (source.expected() <= 0 || request.max_frames < source.expected())
                          ? request.max_frames
                          : source.expected();
  const int sheet_every = std::max(1, planned / kSheetTiles);
  const double fps = request.fps > 0.0 ? request.fps : source.fps();
  cv::Mat frame;  // One for the whole input: Read decodes into it again.
  while (request.max_frames == 0 || report.frames < request.max_frames) {
    double decode = 0.0;
    if (!source.Read(&frame, &read_error, &decode)) break;
    report.decode_ms += decode;
    report.stages.AddDecode(decode);
    if (report.frames == 0) size = frame.size();
    const FrameResult r = pipeline->Track(frame);
    if (r.status == FrameStatus::kBadFrame) {
      return Failed(report, kInputBad, source.name() + ": frame " + std::to_string(r.frame) + ": " + r.error);
    }
    ++report.frames;
    if (request.restart_every > 0 && report.frames % request.restart_every == 0) pipeline->Restart();
    track_ms.push_back(r.timings.total_ms);
    report.tracking_ms += r.timings.total_ms;
    report.stages.Add(r);
    report.tracked += r.has_pose();
    report.head_losses += r.head_lost;
    report.detections += r.status == FrameStatus::kPlaced;
    report.drift_checks += r.drift_checked;
    report.replacements += r.replaced;
    if (r.status == FrameStatus::kPlaced) report.template_points = r.template_points;

    TrackingRow row;
    row.frame = report.frames;
    row.timestamp_s = (report.frames - 1) / fps;
    row.confidence = r.confidence;
    row.success = r.has_pose();
    row.pose = r.pose;
    for (int index : au_index) row.aus.push_back(pipeline->animation()[index]);
    if (r.has_pose()) SetCameraPose(PinholeFor(pipeline->camera(), frame.size()), &row);
    if (r.focal_updated) {
      progress.Interrupt();
      std::fprintf(stderr, "%s: frame %d: %s\n", source.name().c_str(), r.frame,
                   pipeline->focal_estimate().Describe().c_str());
    }
    if (r.has_pose()) ProjectPoints(*pipeline, r.pose, request.points, &row.points_px);
    csv.Write(row);
    if (!request.mouth_figure.empty()) {
      TrackingRow mouth_row = row;
      mouth_row.aus.clear();
      for (int k : mouth_columns) mouth_row.aus.push_back(k < static_cast<int>(row.aus.size()) ? row.aus[k] : 0.0);
      mouth_rows.push_back(mouth_row);
      constexpr int kMouthTiles = 10;
      const int every = std::max(1, planned / kMouthTiles);
      if (r.has_pose() && (report.frames - 1) % every == every / 2 && static_cast<int>(mouths.size()) < kMouthTiles) {
        const cv::Mat image = pipeline->NeutralMouthImage();
        if (!image.empty()) mouths.emplace_back(report.frames, image.clone());
      }
    }

    const bool sheet_frame = !request.contact_sheet.empty() && (report.frames - 1) % sheet_every == sheet_every / 2 &&
                             static_cast<int>(sheet.size()) < kSheetTiles;
    if (!request.overlay.empty() || sheet_frame) {
      // One drawing serves the overlay video and the contact sheet; frames
      // of another size than the first are skipped (the tracker restarts).
      cv::Mat canvas = ToBgr8(frame);
      if (canvas.size() == size) {
        DrawOverlay(*pipeline, r, row, request.points == TrackRequest::Points::kLandmarks, &canvas);
        if (sheet_frame) {
          cv::Mat tile;
          cv::resize(canvas, tile, cv::Size(320, std::max(1, 320 * size.height / size.width)), 0, 0, cv::INTER_AREA);
          sheet.push_back(tile);
        }
        if (!request.overlay.empty()) {
          if (!overlay.isOpened()) {
            const bool avi = std::filesystem::path(request.overlay).extension() == ".avi";
            const int fourcc =
                avi ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G') : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
            if (!overlay.open(overlay_temp, fourcc, fps, size)) {
              return Failed(report, kInputBad, request.overlay + ": cannot open the overlay video for writing");
            }
          }
          overlay.write(canvas);
        }
      }
    }
    progress.Update(report.frames, planned, report.tracked);
  }
  if (overlay.isOpened()) {
    overlay.release();
    if (!RenameIntoPlace(overlay_temp, request.overlay, &error)) return Failed(report, kInputBad, error);
    overlay_guard.path.clear();
  }
  if (!sheet.empty() && !WriteContactSheet(sheet, request.contact_sheet, &error)) {
    return Failed(report, kInputBad, error);
  }
  if (!request.mouth_figure.empty() && !mouth_rows.empty()) {
    const cv::Mat figure = PlotMouthUnits(source.name() + ": mouth units, and the mouth rectified without them",
                                          mouth_rows, mouth_units, mouths);
    const std::string temp = TempPathFor(request.mouth_figure);
    bool written = false;
    try {
      written = cv::imwrite(temp, figure);
    } catch (const cv::Exception&) {
      written = false;
    }
    if (!written || !RenameIntoPlace(temp, request.mouth_figure, &error)) {
      std::remove(temp.c_str());
      return Failed(report, kInputBad, request.mouth_figure + ": cannot write the mouth figure");
    }
  }
  if (!read_error.empty()) return Failed(report, kInputBad, read_error);
  if (report.frames == 0) {
    return Failed(report, kInputBad, source.name() + ": no frame could be read (empty or corrupt input)");
  }
  if (!csv.Close(&error)) return Failed(report, kInputBad, error);
  report.csv_written = true;
  report.median_ms = ComputeStats(track_ms).median;
  if (source.expected() > 0 && report.frames < source.expected() - 1 && request.max_frames == 0) {
    return Failed(report, kInputBad,
                  source.name() + ": the video ended after " + std::to_string(report.frames) + " of its " +
                      std::to_string(source.expected()) +
                      " frames (truncated or corrupt); the CSV holds the frames read");
  }
  report.camera = pipeline->camera().Describe();
  if (pipeline->camera().pinhole() && pipeline->estimates_focal())
    report.camera += "; " + pipeline->focal_estimate().Describe();
  if (report.tracked == 0) return Failed(report, kInputNoFace, source.name() + ": no face was found in any frame");
  return report;
}

std::string SummaryLine(const TrackRequest& request, const TrackReport& report) {
  char text[512];
  std::snprintf(
      text, sizeof(text),
      "%s: %d frames, tracked %d (%.1f%%), %d head losses, %d detections (template of %d points), %d drift "
      "checks, %d re-placements; tracking "
      "%.2f ms/frame mean, %.2f median; decoding %.2f ms/frame; camera %s; wrote %s%s%s",
      request.input.Name().c_str(), report.frames, report.tracked, 100.0 * report.tracked / std::max(1, report.frames),
      report.head_losses, report.detections, report.template_points, report.drift_checks, report.replacements,
      report.tracking_ms / std::max(1, report.frames), report.median_ms, report.decode_ms / std::max(1, report.frames),
      report.camera.c_str(), request.out_csv.c_str(), request.overlay.empty() ? "" : ", ", request.overlay.c_str());
  return text;
}

}  // namespace facetrack
