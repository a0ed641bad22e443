#include <facetrack/trackers/focal_estimator.h>

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include <facetrack/core/option_check.h>
#include <facetrack/solvers/deformable_point_cost.h>
#include <facetrack/solvers/focal_registration_cost.h>
#include <facetrack/solvers/solve.h>

namespace facetrack {
namespace {

// The angle of the rotation between two poses, degrees.
double AngleBetweenDeg(const Pose& a, const Pose& b) {
  const Eigen::Matrix3d ra = RotationMatrix(a.rx(), a.ry(), a.rz());
  const Eigen::Matrix3d rb = RotationMatrix(b.rx(), b.ry(), b.rz());
  const double c = std::clamp(((ra.transpose() * rb).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * kDegreesPerRadian;
}

// The focal length's standard deviation at the solution, from the
// problem's covariance with the residuals' variance measured on them.
double FocalSd(ceres::Problem* problem, double* focal, double variance) {
  ceres::Covariance::Options options;
  // Sparse QR: the pose blocks do not couple with each other. A
  // rank-deficient problem fails here, which counts as an unbounded spread.
  options.algorithm_type = ceres::SPARSE_QR;
  ceres::Covariance covariance(options);
  const std::vector<std::pair<const double*, const double*>> blocks = {{focal, focal}};
  if (!covariance.Compute(blocks, problem)) return std::numeric_limits<double>::infinity();
  double c = 0.0;
  if (!covariance.GetCovarianceBlock(focal, focal, &c)) return std::numeric_limits<double>::infinity();
  return std::sqrt(std::max(0.0, c * variance));
}

}  // namespace

bool FocalEstimatorOptions::Check(std::string* error) const {
  return OptionCheck("focal estimate", error)
             .InRange("max_key_frames", max_key_frames, 4, 100)
             .Above("key_frame_turn_deg", key_frame_turn_deg, 0.0)
             .AtLeast("min_points", min_points, 6)
             .AtLeast("max_tracks", max_tracks, min_points)
             .Above("min_spread_deg", min_spread_deg, 0.0)
             .Above("max_relative_sd", max_relative_sd, 0.0)
             .That(min_widths > 0.0 && min_widths < max_widths, "range must have 0 < min_widths < max_widths, got " +
                                                                    OptionValue(min_widths) + ".." +
                                                                    OptionValue(max_widths))
             .Above("huber_px", huber_px, 0.0)
             .Above("offset_sd", offset_sd, 0.0)
             .ok() &&
         solve.Check(error);
}

std::string FocalEstimate::Describe() const {
  char text[200];
  if (!solved) {
    std::snprintf(text, sizeof(text), "focal length not estimated: %d key frames spanning %.0f deg", key_frames,
                  spread_deg);
  } else {
    std::snprintf(text, sizeof(text),
                  "focal length %.0f px +- %.1f %% (%s) from %d key frames spanning %.0f deg, %.2f px RMS, %.1f ms", fx,
                  100.0 * relative_sd, trusted ? "used" : "not trusted", key_frames, spread_deg, rms_px, time_ms);
  }
  return text;
}

double RotationSpreadDeg(const std::vector<FocalKeyFrame>& key_frames) {
  double spread = 0.0;
  for (size_t i = 0; i < key_frames.size(); ++i) {
    for (size_t j = i + 1; j < key_frames.size(); ++j) {
      spread = std::max(spread, AngleBetweenDeg(key_frames[i].pose, key_frames[j].pose));
    }
  }
  return spread;
}

bool WantsKeyFrame(const std::vector<FocalKeyFrame>& key_frames, const Pose& pose,
                   const FocalEstimatorOptions& options) {
  if (static_cast<int>(key_frames.size()) >= options.max_key_frames) return false;
  for (const FocalKeyFrame& k : key_frames) {
    if (AngleBetweenDeg(k.pose, pose) < options.key_frame_turn_deg) return false;
  }
  return true;
}

FocalEstimate EstimateFocalLength(const std::vector<FocalKeyFrame>& key_frames, const Camera& camera, int width,
                                  const FocalEstimatorOptions& options) {
  CHECK(camera.pinhole()) << "the focal estimate needs a pinhole camera";
  const auto t0 = std::chrono::steady_clock::now();
  FocalEstimate estimate;
  estimate.key_frames = static_cast<int>(key_frames.size());
  estimate.spread_deg = RotationSpreadDeg(key_frames);
  if (estimate.key_frames < 4 || estimate.spread_deg < options.min_spread_deg) return estimate;

  // Every key frame's pose and the one focal length, from the camera's.
  double focal = camera.fx;
  estimate.poses.reserve(key_frames.size());
  for (const FocalKeyFrame& k : key_frames) estimate.poses.push_back(k.pose);
  ceres::Problem problem;
  int residuals = 0;
  std::map<int, Eigen::Vector2d> offsets;  // Per track.
  for (const FocalKeyFrame& k : key_frames) {
    for (int t : k.tracks) offsets.emplace(t, Eigen::Vector2d::Zero());
  }
  for (size_t f = 0; f < key_frames.size(); ++f) {
    for (size_t i = 0; i < key_frames[f].points.size(); ++i) {
      problem.AddResidualBlock(
          FocalRegistrationCost::Create(key_frames[f].points[i], key_frames[f].observed_px[i], camera),
          new ceres::HuberLoss(options.huber_px), estimate.poses[f].data(), &focal,
          offsets[key_frames[f].tracks[i]].data());
      residuals += 2;
    }
  }
  // The offsets are small: a weak prior keeps a track seen in one view from wandering.
  for (auto& [track, offset] : offsets) {
    problem.AddResidualBlock(new CoefficientPriorCost(Eigen::Vector2d::Constant(options.offset_sd)), nullptr,
                             offset.data());
    residuals += 2;
  }
  problem.SetParameterLowerBound(&focal, 0, options.min_widths * width);
  problem.SetParameterUpperBound(&focal, 0, options.max_widths * width);
  // The offsets eliminated first, as bundle adjustment eliminates its
  // points (no residual holds two of them): the system left is the poses'
  // and the focal length's, 6K + 1 unknowns.
  ceres::Solver::Options solver = CeresSolverOptions(options.solve);
  solver.linear_solver_type = ceres::DENSE_SCHUR;
  auto* ordering = new ceres::ParameterBlockOrdering;
  for (auto& [track, offset] : offsets) ordering->AddElementToGroup(offset.data(), 0);
  for (Pose& pose : estimate.poses) ordering->AddElementToGroup(pose.data(), 1);
  ordering->AddElementToGroup(&focal, 1);
  solver.linear_solver_ordering.reset(ordering);
  const SolveSummary summary = Solve(solver, &problem);
  if (!summary.usable || !std::isfinite(focal)) return estimate;

  estimate.solved = true;
  estimate.fx = focal;
  const int parameters = 6 * estimate.key_frames + 2 * static_cast<int>(offsets.size()) + 1;
  const double variance = 2.0 * summary.final_cost / std::max(1, residuals - parameters);
  estimate.rms_px = std::sqrt(2.0 * summary.final_cost / std::max(1, residuals));
  estimate.relative_sd = FocalSd(&problem, &focal, variance) / focal;
  // At a bound the solution is the bound's, not the views'.
  const bool at_bound = focal <= options.min_widths * width * 1.001 || focal >= options.max_widths * width * 0.999;
  estimate.trusted = !at_bound && estimate.relative_sd <= options.max_relative_sd;
  estimate.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return estimate;
}

}  // namespace facetrack
