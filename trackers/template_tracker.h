#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <facetrack/core/camera.h>
#include <facetrack/core/pose.h>
#include <facetrack/solvers/robust_residual.h>
#include <facetrack/solvers/solve_options.h>
#include <facetrack/solvers/zssd_normalization.h>
#include <facetrack/trackers/head_template.h>

namespace facetrack {

struct TemplateTrackerOptions {
  HeadTemplateOptions grid;      // The template's point grid.
  bool remove_outliers = true;   // eq. 33-35: drop the previous frame's occluded points.
  double outlier_sigma = 1.0;    // eq. 33: a point is an outlier when e^2 > this * sigma_x (thesis: 1). > 0.
  double max_outlier_share = 0.5;  // At most this share of the points is dropped (the worst first). 0..0.9.
  // A robust loss on each point's residual, so that points an occluder
  // covers in this frame stop pulling the pose before eq. 33 drops them in
  // the next (docs/robust_fitting.md). Its scale is loss_contrast times the
  // template's intensity spread (its standard deviation over the points):
  // a point whose intensity is off by more than that counts less and less.
  // Kind::kNone: least squares, as the thesis. loss_contrast > 0.
  RobustLoss::Kind loss = RobustLoss::Kind::kGemanMcClure;
  double loss_contrast = 0.25;
  // Where the image mean and spread of the residual (eq. 30) come from: the
  // previous fitted frame (the thesis: fails on sudden light changes), or
  // this frame at the starting pose (one more pass over the points; follows
  // a sudden change). docs/decisions.md measures both.
  enum class Normalization { kPreviousFrame, kStartPose };
  Normalization normalization = Normalization::kStartPose;
  // The face's points of a frame: those whose residual's size (eq. 30)
  // lies within so many median absolute deviations (scaled to a standard
  // deviation) of its median; an occluder's are left out
  // (docs/robust_fitting.md, "Occluders on a low-contrast face"). 0: every
  // point used, the thesis. >= 0.
  // - face_mads: FaceZssd(), the error over the face's points, on which
  //   the Pipeline accepts a frame where the optical flow agrees
  //   (PipelineOptions::occluded_agreement_px).
  // - normalization_mads: the start normalisation's means and contrast
  //   (Normalization::kStartPose), which a bright occluder would shift for
  //   every point. Looser: a turned head's far side matches the frontal
  //   template worse, and leaving it out let the yaw run away.
  double face_mads = 2.0;
  double normalization_mads = 5.0;
  // The model's depth gain (TemplateCost) fitted beside the pose, held to its
  // previous value by a prior of this standard deviation per frame, so that
  // it settles over the frames in which the head turns (the spread is for a
  // 400-point template, scaled with the square root of the points used).
  // 0: not fitted. >= 0.
  double depth_gain_stddev = 0.5;
  // Thesis table 1: at most 10 iterations. The solve stops when an
  // iteration lowers the cost by less than 1e-4 of it (docs/decisions.md).
  SolveOptions solve{10, 1e-4};
  bool Check(std::string* error) const;
};

// The template tracker's state carried from one frame to the next (held by
// the Pipeline): the previous fitted frame's normalisation and outliers.
struct TemplateTrackState {
  double depth_gain = 1.0;          // The model's fitted depth gain (TemplateCost); 1 at initialisation.
  ZssdNormalization normalization;  // eq. 30-32, from the previous fitted frame.
  std::vector<bool> outliers;       // eq. 33: excluded in this frame. One per template point.
  int points_used_before = 0;       // N_{p,t-1} of eq. 32.
};

struct TemplateResult {
  Pose pose;
  SolveSummary summary;
  double zssd = 0.0;         // eq. 26 at the result over the points used: 0 perfect, 2 uncorrelated.
  int points_used = 0;       // N_p.
  TemplateTrackState next;   // For the next frame: normalisation at the result, new outliers.
};

// Refines a pose with the ZSSD-N template residual (thesis section 4.2.3):
// builds one ceres::Problem of a TemplateCost over the inlier points, solves
// it from `start`, then measures the result and the next frame's outliers.
// image: the frame as CV_32FC1 (smoothed as the template was).
// camera: the one the pose projects through (core/camera.h).
TemplateResult RefinePose(const cv::Mat& image, const HeadTemplate& head, const std::vector<Eigen::Vector3d>& points,
                          const TemplateTrackState& state, const Pose& start, const Camera& camera,
                          const TemplateTrackerOptions& options);

// eq. 26 at `result` (RefinePose's from `state`) over the face's points
// among those it used (TemplateTrackerOptions::face_mads; 0: all of them,
// result.zssd): the error of a frame an occluder covers part of, which the
// Pipeline judges where the optical flow agrees (PipelineOptions::
// occluded_agreement_px).
double FaceZssd(const cv::Mat& image, const HeadTemplate& head, const std::vector<Eigen::Vector3d>& points,
                const TemplateTrackState& state, const TemplateResult& result, const Camera& camera,
                const TemplateTrackerOptions& options);

// The state at the frame the template was taken from.
TemplateTrackState InitialTemplateState(const HeadTemplate& head);

// How one part of the face matches its template: the template points
// `which` alone (indices), on `shape` at `pose` with `depth_gain`.
struct PartMatch {
  double zssd = 0.0;  // eq. 26 normalised over the points: 0 perfect, 2 uncorrelated (0 for no points).
  double gain = 1.0;  // The light's gain: the image's mean over the points against the template's, mean I /
                      // mean I_T (1 for no points, or either mean under one grey level). Motion blur leaves it,
                      // as it does not a ratio of spreads. > 0.
};
// The Pipeline's mouth cover (MouthTrackerOptions::cover_ratio) and the
// light on the mouth (MouthTrackerOptions::follow_light).
PartMatch MatchOver(const cv::Mat& image, const HeadTemplate& head, const Eigen::Matrix3Xd& shape,
                    const std::vector<Eigen::Vector3i>& triangles, const std::vector<int>& which, const Pose& pose,
                    double depth_gain, const Camera& camera);

}  // namespace facetrack
