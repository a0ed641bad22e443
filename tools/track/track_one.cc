#include <facetrack/tools/track/track_one.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <tuple>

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

// White text outlined in black, legible on any frame.
void DrawLabel(const std::string& text, const cv::Point& at, cv::Mat* image) {
  cv::putText(*image, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(*image, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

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
  char event[64] = "";
  if (r.status == FrameStatus::kPlaced) std::snprintf(event, sizeof(event), "  (detected)");
  if (r.replaced) std::snprintf(event, sizeof(event), "  (placed again: drift %.2f)", r.drift);
  std::snprintf(text, sizeof(text), "frame %d  conf %.2f%s", r.frame, r.confidence, event);
  DrawLabel(text, cv::Point(10, canvas->rows - 12), canvas);
}

// Writes an image through a temporary file and a rename; false with a
// message naming the path and `what` it is.
bool WriteImage(const cv::Mat& image, const std::string& path, const std::string& what, std::string* error) {
  const std::string temp = TempPathFor(path);
  bool written = false;
  try {
    written = cv::imwrite(temp, image);
  } catch (const cv::Exception&) {
    written = false;
  }
  if (!written) {
    std::remove(temp.c_str());
    *error = path + ": cannot write the " + what;
    return false;
  }
  return RenameIntoPlace(temp, path, error);
}

// The tiles in a grid four wide.
bool WriteContactSheet(const std::vector<cv::Mat>& sheet, const std::string& path, std::string* error) {
  cv::Mat grid(sheet[0].rows * static_cast<int>((sheet.size() + 3) / 4), sheet[0].cols * 4, CV_8UC3,
               cv::Scalar(32, 32, 32));
  for (size_t i = 0; i < sheet.size(); ++i) {
    sheet[i].copyTo(grid(cv::Rect(static_cast<int>(i % 4) * sheet[0].cols, static_cast<int>(i / 4) * sheet[0].rows,
                                  sheet[0].cols, sheet[0].rows)));
  }
  return WriteImage(grid, path, "contact sheet", error);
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

// The frames this run will track: --max_frames where it stops first, else
// the source's count (0: not known).
int PlannedFrames(const TrackRequest& request, const FrameSource& source) {
  return request.max_frames > 0 && (source.expected() <= 0 || request.max_frames < source.expected())
             ? request.max_frames
             : source.expected();
}

// A frame's result added to the report's counts.
void Count(const FrameResult& r, TrackReport* report) {
  report->tracking_ms += r.timings.total_ms;
  report->stages.Add(r);
  report->tracked += r.has_pose();
  report->head_losses += r.head_lost;
  report->detections += r.status == FrameStatus::kPlaced;
  report->drift_checks += r.drift_checked;
  report->replacements += r.replaced;
  report->placements_refined += r.views_adopted;
  if (r.status == FrameStatus::kPlaced) report->template_points = r.template_points;
}

// The CSV row of a frame's result (docs/conventions.md).
TrackingRow RowOf(const Pipeline& pipeline, const FrameResult& r, int frame_number, double fps,
                  const std::vector<int>& au_index, TrackRequest::Points points, const cv::Size& frame_size) {
  TrackingRow row;
  row.frame = frame_number;
  row.timestamp_s = (frame_number - 1) / fps;
  row.confidence = r.confidence;
  row.success = r.has_pose();
  row.pose = r.pose;
  for (int index : au_index) row.aus.push_back(pipeline.animation()[index]);
  if (r.has_pose()) {
    SetCameraPose(PinholeFor(pipeline.camera(), frame_size), &row);
    ProjectPoints(pipeline, r.pose, points, &row.points_px);
  }
  return row;
}

// --mouth_figure and --eyebrow_figure: a feature's units in every frame,
// and its rectified image at kTiles frames spread over the run.
class UnitFigure {
 public:
  enum class Feature { kMouth, kEyebrows };
  UnitFigure(const TrackRequest& request, int planned, Feature feature)
      : feature_(feature),
        path_(feature == Feature::kMouth ? request.mouth_figure : request.eyebrow_figure),
        planned_(planned) {
    for (size_t k = 0; k < request.au_names.size(); ++k) {
      const bool brow = request.au_names[k].find("eyebrow") != std::string::npos;
      if (brow == (feature == Feature::kEyebrows)) {
        units_.push_back(request.au_names[k]);
        columns_.push_back(static_cast<int>(k));
      }
    }
  }

  void Add(const Pipeline& pipeline, const FrameResult& r, const TrackingRow& row) {
    if (path_.empty()) return;
    TrackingRow unit_row = row;
    unit_row.aus.clear();
    for (int k : columns_) unit_row.aus.push_back(k < static_cast<int>(row.aus.size()) ? row.aus[k] : 0.0);
    rows_.push_back(unit_row);
    const int every = std::max(1, planned_ / kTiles);
    if (r.has_pose() && (row.frame - 1) % every == every / 2 && static_cast<int>(tiles_.size()) < kTiles) {
      const cv::Mat image = feature_ == Feature::kMouth ? pipeline.NeutralMouthImage() : pipeline.EyebrowImage();
      if (!image.empty()) tiles_.emplace_back(row.frame, image.clone());
    }
  }

  bool Write(const std::string& source_name, std::string* error) const {
    if (path_.empty() || rows_.empty()) return true;
    const bool mouth = feature_ == Feature::kMouth;
    const cv::Mat figure =
        PlotUnits(source_name + (mouth ? ": mouth units, and the mouth rectified without them"
                                       : ": eyebrow units, and the brows rectified as the tracker matches them"),
                  rows_, units_, tiles_);
    return WriteImage(figure, path_, mouth ? "mouth figure" : "eyebrow figure", error);
  }

 private:
  static constexpr int kTiles = 10;
  Feature feature_;
  std::string path_;
  int planned_;
  std::vector<std::string> units_;
  std::vector<int> columns_;
  std::vector<TrackingRow> rows_;
  std::vector<std::pair<int, cv::Mat>> tiles_;
};

// --overlay and --contact_sheet: one drawing of a frame serves both. Frames
// of another size than the first are skipped (the tracker restarts). A
// half-written overlay is removed unless Finish() renamed it into place.
class Pictures {
 public:
  Pictures(const TrackRequest& request, double fps, int planned)
      : overlay_path_(request.overlay),
        sheet_path_(request.contact_sheet),
        replacement_path_(request.replacement_sheet),
        landmarks_(request.points == TrackRequest::Points::kLandmarks),
        fps_(fps),
        sheet_every_(std::max(1, planned / kSheetTiles)),
        overlay_temp_(request.overlay.empty() ? "" : TempPathFor(request.overlay)) {}
  ~Pictures() {
    if (overlay_.isOpened()) overlay_.release();
    if (!overlay_temp_.empty()) std::remove(overlay_temp_.c_str());
  }

  bool Add(const cv::Mat& frame, const Pipeline& pipeline, const FrameResult& r, const TrackingRow& row,
           std::string* error) {
    if (size_.empty()) size_ = frame.size();
    const bool sheet_frame = !sheet_path_.empty() && (row.frame - 1) % sheet_every_ == sheet_every_ / 2 &&
                             static_cast<int>(sheet_.size()) < kSheetTiles;
    const bool replaced = !replacement_path_.empty() && r.replaced;
    replacements_ += replaced ? 1 : 0;
    const bool replacement_frame = replaced && static_cast<int>(replacement_sheet_.size()) + 2 <= kSheetTiles;
    if (overlay_path_.empty() && !sheet_frame && !replacement_frame) return true;
    cv::Mat canvas = ToBgr8(frame);
    if (canvas.size() != size_) return true;
    if (replacement_frame) AddReplacement(canvas, pipeline, r);
    DrawOverlay(pipeline, r, row, landmarks_, &canvas);
    if (sheet_frame) sheet_.push_back(Tile(canvas));
    if (overlay_path_.empty()) return true;
    if (!overlay_.isOpened() && !OpenOverlay()) {
      *error = overlay_path_ + ": cannot open the overlay video for writing";
      return false;
    }
    overlay_.write(canvas);
    return true;
  }

  // The overlay renamed into place and the contact sheets written (the
  // re-placements' only where there was one: `note` says so otherwise).
  bool Finish(std::string* note, std::string* error) {
    if (overlay_.isOpened()) {
      overlay_.release();
      if (!RenameIntoPlace(overlay_temp_, overlay_path_, error)) return false;
      overlay_temp_.clear();
    }
    if (!replacement_path_.empty()) {
      *note = replacements_ == 0
                  ? "no drift check placed the model again: " + replacement_path_ + " not written"
                  : std::to_string(replacements_) + " re-placements" +
                        (replacements_ > kSheetTiles / 2 ? ", the first 6" : "") + " in " + replacement_path_;
    }
    return (sheet_.empty() || WriteContactSheet(sheet_, sheet_path_, error)) &&
           (replacement_sheet_.empty() || WriteContactSheet(replacement_sheet_, replacement_path_, error));
  }

 private:
  static constexpr int kSheetTiles = 12;

  cv::Mat Tile(const cv::Mat& canvas) const {
    cv::Mat tile;
    cv::resize(canvas, tile, cv::Size(320, std::max(1, 320 * size_.height / size_.width)), 0, 0, cv::INTER_AREA);
    return tile;
  }

  // A re-placement seen close, two tiles: the drifted mesh (red) and the
  // new one (green), each on the frame, over the region of both grown by
  // half, at 320 x 240, labelled.
  void AddReplacement(const cv::Mat& frame, const Pipeline& pipeline, const FrameResult& r) {
    char drifted[96];
    std::snprintf(drifted, sizeof(drifted), "frame %d: drift %.2f", r.frame, r.drift);
    const std::tuple<const Eigen::Matrix3Xd*, Pose, cv::Scalar, std::string> meshes[] = {
        {&r.drifted_shape, r.drifted_pose, cv::Scalar(40, 40, 230), drifted},
        {&pipeline.shape(), r.pose, cv::Scalar(60, 230, 60), "placed again"}};
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const auto& [shape, pose, colour, text] : meshes) {
      const PoseCamera<double> view(pose.data(), pipeline.camera());
      for (int i = 0; i < shape->cols(); ++i) {
        const Eigen::Vector2d p = view.Project(shape->col(i));
        x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y()), x1 = std::max(x1, p.x()), y1 = std::max(y1, p.y());
      }
    }
    const double half_h = std::max({(y1 - y0) * 0.75, (x1 - x0) * 0.75 * 0.75, 16.0});
    const cv::Point2d centre((x0 + x1) / 2, (y0 + y1) / 2);
    const cv::Rect wanted(cv::Point(static_cast<int>(centre.x - half_h / 0.75), static_cast<int>(centre.y - half_h)),
                          cv::Point(static_cast<int>(centre.x + half_h / 0.75), static_cast<int>(centre.y + half_h)));
    const cv::Rect region = wanted & cv::Rect(0, 0, frame.cols, frame.rows);
    for (const auto& [shape, pose, colour, text] : meshes) {
      cv::Mat canvas = frame.clone();
      DrawWireframe(*shape, pipeline.model().triangles, pose, pipeline.camera(), colour, true, &canvas);
      cv::Mat tile(240, 320, CV_8UC3, cv::Scalar(0, 0, 0));
      if (region.area() > 0) cv::resize(canvas(region), tile, tile.size(), 0, 0, cv::INTER_AREA);
      DrawLabel(text, cv::Point(8, 230), &tile);
      replacement_sheet_.push_back(tile);
    }
  }

  bool OpenOverlay() {
    const bool avi = std::filesystem::path(overlay_path_).extension() == ".avi";
    const int fourcc = avi ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G') : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
    return overlay_.open(overlay_temp_, fourcc, fps_, size_);
  }

  std::string overlay_path_, sheet_path_, replacement_path_;
  bool landmarks_;
  double fps_;
  int sheet_every_;
  std::string overlay_temp_;
  cv::Size size_;
  cv::VideoWriter overlay_;
  std::vector<cv::Mat> sheet_, replacement_sheet_;
  int replacements_ = 0;
};

// A frame's news of the camera and the placement: the focal estimate it
// trusted, the placement it refined.
std::string WhatTheFramesTold(const Pipeline& pipeline, const FrameResult& r) {
  std::string text = r.focal_updated ? pipeline.focal_estimate().Describe() : "";
  if (r.placement_refined) text += (text.empty() ? "" : "; ") + pipeline.placement_refinement().Describe();
  return text;
}

// The input's end: the CSV closed, and the report's verdict on what was
// read (a read error, no frame, a truncated video, no face).
TrackReport Conclude(const Pipeline& pipeline, const TrackRequest& request, const FrameSource& source,
                     const std::string& read_error, TrackingCsvWriter* csv, TrackReport report) {
  std::string error;
  if (!read_error.empty()) return Failed(report, kInputBad, read_error);
  if (report.frames == 0) {
    return Failed(report, kInputBad, source.name() + ": no frame could be read (empty or corrupt input)");
  }
  if (!csv->Close(&error)) return Failed(report, kInputBad, error);
  report.csv_written = true;
  if (source.expected() > 0 && report.frames < source.expected() - 1 && request.max_frames == 0) {
    return Failed(report, kInputBad,
                  source.name() + ": the video ended after " + std::to_string(report.frames) + " of its " +
                      std::to_string(source.expected()) +
                      " frames (truncated or corrupt); the CSV holds the frames read");
  }
  report.camera = pipeline.camera().Describe();
  report.final_camera = pipeline.camera();
  report.camera_source = !pipeline.camera().pinhole()        ? "weak"
                         : pipeline.focal_given()            ? "given"
                         : pipeline.focal_estimate().trusted ? "estimated"
                                                             : "prior";
  if (pipeline.camera().pinhole() && (pipeline.estimates_focal() || pipeline.focal_estimate().solved)) {
    report.camera += "; " + pipeline.focal_estimate().Describe();  // Searched for, used or not.
  }
  if (pipeline.placement_refinement().refined) report.camera += "; " + pipeline.placement_refinement().Describe();
  if (report.tracked == 0) return Failed(report, kInputNoFace, source.name() + ": no face was found in any frame");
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

namespace {

// One pass over the input. With `rewind_at`, a frame whose focal estimate
// is trusted ends the pass there (its outputs dropped, *rewind_at set).
TrackReport TrackPass(Pipeline* pipeline, const TrackRequest& request, int* rewind_at) {
  TrackReport report;
  std::string error;
  if (!request.start_csv.empty()) {
    Pose start;
    if (!ReadStartPose(request.start_csv, &start, &error)) return Failed(report, kInputBad, error);
    pipeline->StartAt(start);
  }
  FrameSource source;
  if (!source.Open(request.input, &error)) return Failed(report, kInputBad, error);
  source.AlsoGrey();  // Converted where it is decoded: on the second core when decoding ahead.
  if (request.decode_ahead) source.StartDecodingAhead(kDecodeAheadFrames);
  const CandideModel& model = pipeline->model();
  std::vector<int> au_index;
  for (const std::string& name : request.au_names) au_index.push_back(model.FindAnimationUnit(name));
  const int num_points = request.points == TrackRequest::Points::kVertices    ? model.NumVertices()
                         : request.points == TrackRequest::Points::kLandmarks ? 68
                                                                              : 0;
  TrackingCsvWriter csv(request.out_csv, request.au_names, false, true, num_points);
  if (!csv.Open(&error)) return Failed(report, kInputBad, error);

  const int planned = PlannedFrames(request, source);
  const double fps = request.fps > 0.0 ? request.fps : source.fps();
  Pictures pictures(request, fps, planned);
  UnitFigure mouth_figure(request, planned, UnitFigure::Feature::kMouth);
  UnitFigure eyebrow_figure(request, planned, UnitFigure::Feature::kEyebrows);
  ProgressLine progress(request.progress);
  std::vector<double> track_ms;
  std::string read_error;
  cv::Mat frame, grey;  // One of each for the whole input: Read decodes into them again.
  while (request.max_frames == 0 || report.frames < request.max_frames) {
    double decode = 0.0;
    if (!source.Read(&frame, &read_error, &decode, &grey)) break;
    report.decode_ms += decode;
    report.stages.AddDecode(decode);
    const FrameResult r = pipeline->Track(grey);
    if (r.status == FrameStatus::kBadFrame) {
      return Failed(report, kInputBad, source.name() + ": frame " + std::to_string(r.frame) + ": " + r.error);
    }
    ++report.frames;
    if (request.restart_every > 0 && report.frames % request.restart_every == 0) pipeline->Restart();
    track_ms.push_back(r.timings.total_ms);
    Count(r, &report);
    const TrackingRow row = RowOf(*pipeline, r, report.frames, fps, au_index, request.points, frame.size());
    if (r.focal_updated || r.placement_refined) {
      progress.Interrupt();
      std::fprintf(stderr, "%s: frame %d: %s%s\n", source.name().c_str(), r.frame,
                   WhatTheFramesTold(*pipeline, r).c_str(),
                   rewind_at ? "; tracking again from the first frame through it" : "");
      if (rewind_at) {
        *rewind_at = r.frame;
        return report;
      }
    }
    csv.Write(row);
    mouth_figure.Add(*pipeline, r, row);
    eyebrow_figure.Add(*pipeline, r, row);
    if (!pictures.Add(frame, *pipeline, r, row, &error)) return Failed(report, kInputBad, error);
    progress.Update(report.frames, planned, report.tracked);
  }
  std::string note;
  if (!pictures.Finish(&note, &error) || !mouth_figure.Write(source.name(), &error) ||
      !eyebrow_figure.Write(source.name(), &error)) {
    return Failed(report, kInputBad, error);
  }
  if (!note.empty()) std::fprintf(stderr, "%s: %s\n", source.name().c_str(), note.c_str());
  report.median_ms = ComputeStats(track_ms).median;
  return Conclude(*pipeline, request, source, read_error, &csv, report);
}

}  // namespace

TrackReport TrackOne(Pipeline* pipeline, const TrackRequest& request) {
  const bool may_rewind = request.retrack_after_focal && request.input.kind != InputSpec::Kind::kCamera;
  int rewind_at = 0;
  TrackReport first = TrackPass(pipeline, request, may_rewind ? &rewind_at : nullptr);
  if (rewind_at == 0) return first;
  pipeline->Rewind();
  TrackReport report = TrackPass(pipeline, request, nullptr);
  if (report.status == kInputOk) {
    char note[96];
    std::snprintf(note, sizeof(note), "; tracked again from frame 1 after frame %d (a first pass of %.0f ms)",
                  rewind_at, first.tracking_ms);
    report.camera += note;
  }
  return report;
}

std::string SummaryLine(const TrackRequest& request, const TrackReport& report) {
  // The counts in a buffer of their own; the names, the camera and the paths
  // appended, so that no length of theirs cuts the line short.
  char counts[384];
  std::snprintf(counts, sizeof(counts),
                ": %d frames, tracked %d (%.1f%%), %d head losses, %d detections (template of %d points), %d "
                "placements refined from views, %d drift checks, %d re-placements; tracking "
                "%.2f ms/frame mean, %.2f median; decoding %.2f ms/frame; camera ",
                report.frames, report.tracked, 100.0 * report.tracked / std::max(1, report.frames), report.head_losses,
                report.detections, report.template_points, report.placements_refined, report.drift_checks,
                report.replacements, report.tracking_ms / std::max(1, report.frames), report.median_ms,
                report.decode_ms / std::max(1, report.frames));
  return request.input.Name() + counts + report.camera + "; wrote " + request.out_csv +
         (request.overlay.empty() ? "" : ", " + request.overlay);
}

}  // namespace facetrack
