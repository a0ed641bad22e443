#include <facetrack/trackers/landmark_detector.h>

#include <algorithm>

namespace facetrack {
namespace {

// The predictor's box against the points' extent (docs/placement.md, "The
// predictor's box"): medians over the sample photos and videos and the
// synthetic set's first frames, with dlib's own face detector as the truth.
// It is kPointsWidth times the extent (the wider of x and y), its centre
// kPointsShift of the extent right and kPointsRise up from the extent's centre.
constexpr double kPointsWidth = 1.12;
constexpr double kPointsShift = 0.04;
constexpr double kPointsRise = 0.10;

cv::Rect2d Square(double cx, double cy, double width) {
  return cv::Rect2d(cx - 0.5 * width, cy - 0.5 * width, width, width);
}

}  // namespace

cv::Rect2d LandmarkBoxFromPoints(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector2d lo = points.front(), hi = points.front();
  for (const Eigen::Vector2d& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const Eigen::Vector2d centre = 0.5 * (lo + hi);
  return Square(centre.x() + kPointsShift * extent, centre.y() - kPointsRise * extent, kPointsWidth * extent);
}

}  // namespace facetrack
