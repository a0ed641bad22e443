#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include <facetrack/core/candide_model.h>
#include <facetrack/core/camera.h>
#include <facetrack/core/pose.h>
#include <facetrack/solvers/solve_options.h>

namespace facetrack {

struct LandmarkFitOptions {
  // Units fitted beside the pose, by the names of CandideModel::FindShapeUnit /
  // FindAnimationUnit. Unknown names make Fit() fail with a message.
  std::vector<std::string> shape_units = {"head_height",
                                          "eyebrows_vertical_position",
                                          "eyes_vertical_position",
                                          "eyes_width",
                                          "eyes_height",
                                          "eye_separation_distance",
                                          "nose_vertical_position",
                                          "mouth_vertical_position",
                                          "mouth_width",
                                          "eyes_vertical_difference",
                                          "chin_width"};
  std::vector<std::string> animation_units = {
      "upper_lip_raiser",  "jaw_drop",          "lip_stretcher",     "lip_corner_depressor", "raise_l_i_eyebrow",
      "raise_l_m_eyebrow", "raise_l_o_eyebrow", "raise_r_i_eyebrow", "raise_r_m_eyebrow",    "raise_r_o_eyebrow"};
  double shape_prior_stddev = 0.5;      // Gaussian prior on each shape parameter, CANDIDE units. > 0.
  double animation_prior_stddev = 0.3;  // The same for each animation parameter. > 0.
  double landmark_stddev_px = 2.0;      // Landmark noise the prior is weighed against, pixels. > 0.
  // Huber's loss on each landmark's distance beyond this many pixels (a
  // detector's stray point, a jaw point the turned head hides); 0: plain
  // least squares. >= 0.
  double robust_loss_px = 0.0;
  // rx and ry held at the start's (0 without one): the placement's choice,
  // as eq. 14-17 assume a frontal face (docs/placement.md).
  bool hold_tilt = false;
  // rx alone held at the start's: a turn fitted in yaw only, as one frame's
  // points tell the pitch from the face's own proportions worst.
  bool hold_rx = false;
  SolveOptions solve{50};               // The fit runs once per photo: more iterations than tracking.
  // The camera the landmarks were seen through: a photo's is unknown, and
  // weak perspective fits it; a video frame's is the pipeline's.
  Camera camera = Camera::WeakPerspective();
  bool Check(std::string* error) const;
};

// The model fitted to a photo's 68 landmarks: pose and the units' parameters.
struct LandmarkFit {
  Pose pose;
  Eigen::VectorXd shape;      // sigma of eq. 5, one entry per model shape unit (unfitted ones 0).
  Eigen::VectorXd animation;  // alpha of eq. 5, one entry per model animation unit.
  double rms_px = 0.0;        // RMS distance of the fitted vertices to their landmarks.
  SolveSummary summary;
};

// Fits the pose (thesis eq. 3, 4) and the chosen units (eq. 5) to 68 iBUG
// landmarks through Ibug68ToCandide(), as one Ceres problem of
// DeformablePointCost residuals and a CoefficientPriorCost. Started from the
// 2D similarity that maps the model's eye corners onto the landmarks'.
// With `start`, from that pose instead. Returns false with a message for bad
// options or not 68 landmarks.
bool FitModelToLandmarks(const CandideModel& model, const std::vector<Eigen::Vector2d>& landmarks,
                         const LandmarkFitOptions& options, LandmarkFit* fit, std::string* error,
                         const Pose* start = nullptr);

// One frame's view of the face for FitIdentity(): its 68 landmarks, the
// tracked pose the fit starts from, and the frame's expression, held.
struct LandmarkView {
  std::vector<Eigen::Vector2d> landmarks;  // 68, in the iBUG order, the frame's pixels.
  Pose pose;
  Eigen::VectorXd animation;  // alpha of eq. 5, one entry per model animation unit.
};

// The identity of several views: one set of shape units for all, a pose per view.
struct IdentityFit {
  Eigen::VectorXd shape;   // sigma of eq. 5, one entry per model shape unit.
  std::vector<Pose> poses;  // Per view, in the views' order.
  double rms_px = 0.0;      // RMS distance of the fitted vertices to their landmarks, over every view.
  SolveSummary summary;
};

// The shape units of options.shape_units fitted to several views of one
// face at once (eq. 5's sigma shared, each view's pose of eq. 3, 4 free),
// as one Ceres problem of DeformablePointCost residuals, with Huber's loss
// (robust_loss_px) and the Gaussian prior of shape_prior_stddev around
// `base_shape` (sigma, one entry per model shape unit), which also gives
// the units not fitted. The views' expressions are held (animation_units is
// not read); hold_tilt (hold_rx) holds the first view's rx and ry (rx). Poses differing
// between the views tell the face's proportions from its turn, which one
// view cannot (docs/placement.md). False with a message for bad options,
// no view, a view without 68 landmarks or a wrong expression's size.
bool FitIdentity(const CandideModel& model, const std::vector<LandmarkView>& views, const Eigen::VectorXd& base_shape,
                 const LandmarkFitOptions& options, IdentityFit* fit, std::string* error);

// Each view's pose fitted to its landmarks as FitModelToLandmarks() fits a
// placement (the same units, prior and loss of `options`), from the view's
// own pose with its tilt (rx, ry) held: the views' in-plane poses (rz, s,
// tx, ty) by the placement's own measure, to compare with the tracked ones
// (MedianRollCorrection). The views' animation is not read. One fit per
// view, in their order. False with a message for bad options, no view or a
// view without 68 landmarks.
bool FitViewPoses(const CandideModel& model, const std::vector<LandmarkView>& views, const LandmarkFitOptions& options,
                  std::vector<LandmarkFit>* fits, std::string* error);

// How far a placement's roll is off, from views tracked after it: the
// median over the views of their landmarks' roll (`fitted`, FitViewPoses)
// less their tracked one (`tracked`), radians. The template tracker keeps
// the placement's error in every frame it tracks, while the landmark
// predictor's error changes from frame to frame (docs/placement.md). As
// many of each, at least one.
double MedianRollCorrection(const std::vector<Pose>& tracked, const std::vector<Pose>& fitted);

}  // namespace facetrack
