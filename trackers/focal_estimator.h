#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include <facetrack/core/camera.h>
#include <facetrack/core/pose.h>
#include <facetrack/solvers/solve_options.h>

namespace facetrack {

// The focal length from the video itself (docs/camera.md): key frames of
// the tracked head, each its pose and the image points of the rigid
// vertices' own tracks (the Pipeline's), and one Ceres problem over them
// whose parameters are every key frame's pose, an offset per track and one
// focal length shared by all (solvers/focal_registration_cost.h). A head that turns shows the depth of
// the face in the perspective of each view, and the focal length is the one
// that explains all the views with one rigid model.
struct FocalEstimatorOptions {
  int max_key_frames = 12;          // Key frames kept; later frames are not taken. 4..100.
  // A frame becomes a key frame when its rotation is at least this far from
  // every key frame's, degrees. > 0.
  double key_frame_turn_deg = 5.0;
  int min_points = 20;              // Points a frame needs to be a key frame. >= 6.
  int max_tracks = 100;             // Rigid vertices followed for the estimate (every k-th). >= min_points.
  // The estimate is tried once the key frames' rotations span this much
  // (the largest angle between two of them), degrees. > 0.
  double min_spread_deg = 15.0;
  // The estimate is trusted, and used, when its standard deviation (from
  // the problem's covariance) is below this share of it. > 0.
  double max_relative_sd = 0.03;
  // The focal lengths searched, in frame widths: 0.3 is a 118 degree lens,
  // 4 a 14 degree one. 0 < min < max.
  double min_widths = 0.3, max_widths = 4.0;
  double huber_px = 2.0;            // The robust loss's scale: flow points off by more count less. > 0.
  double offset_sd = 0.03;          // The prior on a track's offset from its vertex, model units. > 0.
  SolveOptions solve{50, 1e-8, 1e-10, 1e-8};
  bool Check(std::string* error) const;
};

// One key frame: the head's pose then, and the model's points (the shape
// where their tracks started, model units) with the tracks' image points.
struct FocalKeyFrame {
  Pose pose;
  std::vector<int> tracks;  // Per point: which track (the same point in every key frame).
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> observed_px;
};

// What an estimate gave.
struct FocalEstimate {
  bool solved = false;          // The problem was solved (enough key frames and spread).
  bool trusted = false;         // solved, and relative_sd <= max_relative_sd.
  double fx = 0.0;              // The focal length, pixels (fy at the camera's aspect).
  double relative_sd = 0.0;     // Its standard deviation over it.
  double spread_deg = 0.0;      // The largest angle between two key frames' rotations.
  int key_frames = 0;
  double rms_px = 0.0;          // The points' residual at the solution.
  std::vector<Pose> poses;      // Each key frame's pose at the solution.
  double time_ms = 0.0;         // The solve and the covariance.
  std::string Describe() const; // One line for the log.
};

// The largest angle between two poses' rotations, degrees.
double RotationSpreadDeg(const std::vector<FocalKeyFrame>& key_frames);

// Whether a tracked frame at `pose` is to be a key frame: room left, and its
// rotation key_frame_turn_deg or more from every key frame's.
bool WantsKeyFrame(const std::vector<FocalKeyFrame>& key_frames, const Pose& pose,
                   const FocalEstimatorOptions& options);

// The estimate over `key_frames` through `camera` (a pinhole: its principal
// point and aspect are kept, its fx is the start), for frames `width` wide.
// Not solved (and nothing else set but spread_deg and key_frames) below four
// key frames or min_spread_deg.
FocalEstimate EstimateFocalLength(const std::vector<FocalKeyFrame>& key_frames, const Camera& camera, int width,
                                  const FocalEstimatorOptions& options);

}  // namespace facetrack
