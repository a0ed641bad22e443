#include <facetrack/trackers/optical_flow_tracker.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include <glog/logging.h>
#include <opencv2/video/tracking.hpp>

#include <facetrack/core/option_check.h>
#include <facetrack/solvers/point_registration_cost.h>
#include <facetrack/solvers/solve.h>

namespace facetrack {
namespace {

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The pose fit to the used points' tracked positions from *pose (eq. 20, 21).
SolveSummary FitPose(const Eigen::Matrix3Xd& vertices, const std::vector<Eigen::Vector2d>& tracked,
                     const std::vector<bool>& used, const Camera& camera, const OpticalFlowOptions& options,
                     Pose* pose) {
  std::vector<Eigen::Vector3d> fit_vertices;
  std::vector<Eigen::Vector2d> fit_points;
  for (size_t i = 0; i < used.size(); ++i) {
    if (!used[i]) continue;
    fit_vertices.push_back(vertices.col(i));
    fit_points.push_back(tracked[i]);
  }
  ceres::Problem problem;
  switch (options.residual) {
    case RegistrationResidual::kSummedDistance:
      problem.AddResidualBlock(SummedDistanceCost::Create(fit_vertices, fit_points, camera), nullptr, pose->data());
      break;
    case RegistrationResidual::kPerPoint:
      problem.AddResidualBlock(PointSetRegistrationCost::Create(fit_vertices, fit_points, camera, options.loss),
                               nullptr, pose->data());
      break;
  }
  problem.SetParameterLowerBound(pose->data(), Pose::kScale, 1e-3);
  return Solve(options.solve, &problem);
}

}  // namespace

bool OpticalFlowOptions::Check(std::string* error) const {
  return OptionCheck("optical flow", error)
             .InRange("window_px", window_px, 5, 101)
             .That(window_px % 2 == 1, "window_px must be odd, got " + std::to_string(window_px))
             .InRange("pyramid_levels", pyramid_levels, 0, 6)
             .Above("outlier_c", outlier_c, 0.0)
             .That(!loss.active() || loss.scale > 0.0, "loss scale must be > 0 px, got " + OptionValue(loss.scale))
             .ok() &&
         solve.Check(error);
}

std::vector<bool> DistanceOutliers(const std::vector<double>& distances, const std::vector<bool>& valid, double c) {
  std::vector<double> sq;
  for (size_t i = 0; i < distances.size(); ++i) {
    if (valid[i]) sq.push_back(distances[i] * distances[i]);
  }
  std::vector<bool> outliers(distances.size(), false);
  if (sq.size() < 4) return outliers;
  std::vector<double> sorted = sq;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  double mean = 0.0;
  for (double v : sq) mean += v;
  mean /= sq.size();
  double var = 0.0;
  for (double v : sq) var += (v - mean) * (v - mean);
  const double sigma = std::sqrt(var / sq.size());
  if (!(sigma > 1e-12)) return outliers;
  for (size_t i = 0; i < distances.size(); ++i) {
    if (valid[i]) outliers[i] = std::abs((distances[i] * distances[i] - median) / sigma) > c;  // eq. 23
  }
  return outliers;
}

namespace {

// Pyramidal Lucas-Kanade of the `active` points from the previous pyramid
// to this one (frame pixels; each pyramid of a region with its origin at
// previous_origin, origin): per point, where it went and whether it was
// found. The window, levels and criteria of `options`.
void TrackPoints(const std::vector<cv::Mat>& previous_pyramid, const std::vector<cv::Mat>& pyramid,
                 const std::vector<Eigen::Vector2d>& points, const std::vector<bool>& active,
                 const OpticalFlowOptions& options, const cv::Point& previous_origin, const cv::Point& origin,
                 std::vector<Eigen::Vector2d>* tracked, std::vector<bool>* tracked_ok) {
  const size_t n = points.size();
  tracked->assign(n, Eigen::Vector2d::Zero());
  tracked_ok->assign(n, false);
  std::vector<cv::Point2f> from, to;
  std::vector<int> index;
  for (size_t i = 0; i < n; ++i) {
    if (!active[i]) continue;
    from.emplace_back(static_cast<float>(points[i].x() - previous_origin.x),
                      static_cast<float>(points[i].y() - previous_origin.y));
    // The search starts where the point was, in the other pyramid's pixels.
    to.emplace_back(static_cast<float>(points[i].x() - origin.x), static_cast<float>(points[i].y() - origin.y));
    index.push_back(static_cast<int>(i));
  }
  if (from.empty()) return;
  std::vector<uchar> status;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(previous_pyramid, pyramid, from, to, status, err,
                           cv::Size(options.window_px, options.window_px), options.pyramid_levels,
                           cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.03),
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  for (size_t k = 0; k < index.size(); ++k) {
    if (!status[k]) continue;
    (*tracked)[index[k]] = Eigen::Vector2d(to[k].x + origin.x, to[k].y + origin.y);
    (*tracked_ok)[index[k]] = true;
  }
}

}  // namespace

OpticalFlowResult TrackOpticalFlow(const std::vector<cv::Mat>& previous_pyramid, const std::vector<cv::Mat>& pyramid,
                                   const std::vector<Eigen::Vector2d>& points, const std::vector<bool>& active,
                                   const std::vector<bool>& outliers, const Eigen::Matrix3Xd& vertices,
                                   const Pose& start, const Camera& camera, const OpticalFlowOptions& options,
                                   const cv::Point& previous_origin, const cv::Point& origin) {
  const size_t n = points.size();
  CHECK_EQ(active.size(), n);
  CHECK_EQ(outliers.size(), n);
  CHECK_EQ(static_cast<size_t>(vertices.cols()), n);
  OpticalFlowResult result;
  result.pose = start;
  result.distances.assign(n, 0.0);
  result.outliers_next.assign(n, false);

  auto t0 = std::chrono::steady_clock::now();
  TrackPoints(previous_pyramid, pyramid, points, active, options, previous_origin, origin, &result.tracked,
              &result.tracked_ok);
  result.flow_ms = MsSince(t0);

  t0 = std::chrono::steady_clock::now();
  std::vector<bool> used(n, false);
  for (size_t i = 0; i < n; ++i) {
    if (!result.tracked_ok[i]) continue;
    if (options.remove_outliers && outliers[i]) {
      ++result.points_dropped;
      continue;
    }
    used[i] = true;
  }
  result.points_used = static_cast<int>(std::count(used.begin(), used.end(), true));
  if (result.points_used < 6) {
    result.fit_ms = MsSince(t0);
    return result;  // Not enough to fit six parameters.
  }
  result.summary = FitPose(vertices, result.tracked, used, camera, options, &result.pose);
  result.ok = result.summary.usable;

  // Distances at the fit, for the next frame's outliers (eq. 23) and the
  // switching rule's sigma_optflow (section 4.2.4).
  const PoseCamera<double> view(result.pose.data(), camera);
  std::vector<double> sq;
  for (size_t i = 0; i < n; ++i) {
    if (!result.tracked_ok[i]) continue;
    result.distances[i] = (view.Project(vertices.col(i)) - result.tracked[i]).norm();
    sq.push_back(result.distances[i] * result.distances[i]);
  }
  double mean = 0.0, var = 0.0;
  for (double v : sq) mean += v;
  mean /= std::max<size_t>(1, sq.size());
  for (double v : sq) var += (v - mean) * (v - mean);
  result.sigma_sq_distance = std::sqrt(var / std::max<size_t>(1, sq.size()));
  result.outliers_next = DistanceOutliers(result.distances, result.tracked_ok, options.outlier_c);
  result.fit_ms = MsSince(t0);
  return result;
}

}  // namespace facetrack
