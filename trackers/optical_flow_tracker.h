#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <facetrack/core/camera.h>
#include <facetrack/core/pose.h>
#include <facetrack/solvers/robust_residual.h>
#include <facetrack/solvers/solve_options.h>

namespace facetrack {

// The residual form of the optical-flow registration (docs/solver_benchmark.md compares them).
enum class RegistrationResidual {
  kSummedDistance,  // The thesis's eq. 20, 21: one residual, the sum of the distances.
  kPerPoint,        // Two residuals per point (u, v), each point's distance through `loss`.
};

struct OpticalFlowOptions {
  int window_px = 13;            // Lucas-Kanade window side, pixels. Odd, >= 5 (docs/decisions.md).
  int pyramid_levels = 3;        // Pyramid levels above the frame. 0..6.
  bool remove_outliers = true;   // eq. 23 with the previous frame's distances.
  double outlier_c = 2.0;        // eq. 23: c. > 0.
  RegistrationResidual residual = RegistrationResidual::kPerPoint;
  // kPerPoint's loss on each point's distance, scale in pixels: points that
  // moved with an occluder, not with the head, stop dominating the fit in
  // the frame they go wrong, before eq. 23 can drop them in the next
  // (docs/robust_fitting.md). Kind::kNone: least squares, as the thesis.
  RobustLoss loss{RobustLoss::Kind::kCauchy, 0.5};
  SolveOptions solve;            // Thesis table 1: at most 10 iterations.
  bool Check(std::string* error) const;
};

// One frame of the optical-flow pre-estimation (thesis section 4.2.2).
struct OpticalFlowResult {
  bool ok = false;                     // Enough points tracked and the fit usable.
  Pose pose;                           // The pre-estimate.
  std::vector<Eigen::Vector2d> tracked;  // Per vertex: where the flow took it.
  std::vector<bool> tracked_ok;        // Per vertex: the flow found it (and it was asked for).
  std::vector<double> distances;       // Per vertex: |projected at the fit - tracked|, px (0 where not tracked).
  std::vector<bool> outliers_next;     // eq. 23 on `distances`, for the next frame.
  int points_used = 0;
  int points_dropped = 0;              // Left out as the previous frame's outliers.
  double sigma_sq_distance = 0.0;      // Standard deviation of the squared distances, px^2 (sigma_optflow of 4.2.4).
  SolveSummary summary;
  double flow_ms = 0.0;                // calcOpticalFlowPyrLK.
  double fit_ms = 0.0;                 // Problem building and solve.
};

// Tracks the points (one per model vertex; `active` says which are tracked)
// from the previous to the current frame with pyramidal Lucas-Kanade, and
// fits the pose to them from `start` (eq. 20, 21), leaving out the previous
// frame's outliers. Pyramids come from cv::buildOpticalFlowPyramid with the
// same window and levels. vertices: the model's current shape. camera: the
// one the pose projects through (core/camera.h). A pyramid may be of a region of
// its frame only (the two of the same size): previous_origin and origin are
// their regions' top-left corners in the frame; points and results stay in
// frame pixels.
OpticalFlowResult TrackOpticalFlow(const std::vector<cv::Mat>& previous_pyramid, const std::vector<cv::Mat>& pyramid,
                                   const std::vector<Eigen::Vector2d>& points, const std::vector<bool>& active,
                                   const std::vector<bool>& outliers, const Eigen::Matrix3Xd& vertices,
                                   const Pose& start, const Camera& camera, const OpticalFlowOptions& options,
                                   const cv::Point& previous_origin = cv::Point(), const cv::Point& origin = cv::Point());

// eq. 23 on a set of distances: |(x^2 - M) / sigma| > c, with M the median and
// sigma the standard deviation of the squared distances (docs/decisions.md).
std::vector<bool> DistanceOutliers(const std::vector<double>& distances, const std::vector<bool>& valid, double c);

}  // namespace facetrack
