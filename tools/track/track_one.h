#pragma once

#include <string>
#include <vector>

#include <facetrack/tools/common/frame_source.h>
#include <facetrack/tools/track/timings.h>
#include <facetrack/trackers/pipeline.h>

namespace facetrack {

// The statuses of one input (the exit status of a single-input run).
inline constexpr int kInputOk = 0;
inline constexpr int kInputBad = 1;      // Missing, unreadable, truncated or corrupt input, or an unwritable output.
inline constexpr int kInputNoFace = 3;   // Read, but no frame tracked.
inline constexpr int kInputCrashed = 4;  // Batch runs only: the input's process died (a signal).

// What to track and where to write it.
struct TrackRequest {
  InputSpec input;
  std::string out_csv;        // Required.
  std::string overlay;        // Optional .avi (MJPG) or .mp4 (MPEG-4).
  std::string contact_sheet;  // Optional JPEG/PNG of 12 overlay frames.
  // Optional JPEG/PNG: the frames a drift check placed the model again in
  // (the first 6), each twice: the drifted mesh in red, the new one in green.
  std::string replacement_sheet;
  std::string mouth_figure;   // Optional PNG: the mouth units over time above 10 rectified mouths (needs the mouth).
  std::string eyebrow_figure;  // Optional PNG: the eyebrow units over time above 10 rectified pairs of brows.
  int max_frames = 0;         // 0: all.
  double fps = 0.0;           // Frames per second of the timestamps and the overlay: 0 takes the input's (25 where
                              // it gives none, as a folder of images). >= 0.
  int restart_every = 0;      // Pipeline::Restart() after every N frames (0: never).
  // Optional CSV of the conventions (a ground truth): the pose of its frame 1
  // starts the tracker (Pipeline::StartAt) instead of the face detector.
  std::string start_csv;
  // The x_i, y_i columns: the model's vertices or the 68 iBUG landmarks
  // (core/landmarks.h, Ibug68SurfacePoints), projected.
  enum class Points { kNone, kVertices, kLandmarks };
  Points points = Points::kNone;
  // Where the pipeline estimates the focal length and trusts an estimate,
  // or refines the landmark placement, the input (a video or a folder of
  // images) tracked again from its first frame through it, so that no row
  // keeps the prior's pose or the placement's error (Pipeline::Rewind). A
  // camera is never tracked again.
  bool retrack_after_focal = true;
  bool progress = false;      // A progress line on stderr.
  bool decode_ahead = false;  // Decode the next frames on a second thread while tracking (a second core's work).
  std::vector<std::string> au_names;  // The au_* columns, without the prefix (tools/common/csv.h).
};

// What tracking one input gave.
struct TrackReport {
  int status = kInputOk;
  std::string message;  // Why, when status != kInputOk.
  int frames = 0, tracked = 0, head_losses = 0, detections = 0, template_points = 0;
  int drift_checks = 0, replacements = 0;  // The landmarks' drift checks, and the re-placements they made.
  int placements_refined = 0;              // Placements corrected from their views (PlacementViewsOptions).
  bool csv_written = false;  // out_csv holds the frames read (also for a truncated video or no face).
  double tracking_ms = 0.0, decode_ms = 0.0;  // Summed over the frames.
  double median_ms = 0.0;                     // Tracking, per frame.
  StageTimings stages;
  // The camera at the end (Camera::Describe), what the focal estimate
  // reached, how the placement was refined and, where either sent the
  // input back to its first frame (retrack_after_focal), after which frame
  // and at what cost.
  std::string camera;
  // The camera the rows were tracked through, and where its focal length
  // came from: "given" (--fx, --calibration), "estimated" (a trusted
  // estimate), "prior" (--focal_prior), or "weak" (weak perspective, no
  // intrinsics). Empty where no frame was read.
  Camera final_camera;
  std::string camera_source;
};

// The pose of frame 1 in a CSV of the conventions (start_csv); false with a
// message naming the file when it cannot be read or frame 1 has no pose.
bool ReadStartPose(const std::string& path, Pose* pose, std::string* error);

// Tracks request.input with a freshly initialised pipeline and writes the
// outputs, each to a temporary name renamed when complete: a failure leaves
// none of the new outputs but the CSV of the frames read. With
// retrack_after_focal, a trusted focal estimate ends the first pass
// (its outputs are dropped) and the input is tracked again through it.
TrackReport TrackOne(Pipeline* pipeline, const TrackRequest& request);

// The one-line summary printed at the end of a single-input run.
std::string SummaryLine(const TrackRequest& request, const TrackReport& report);

}  // namespace facetrack
