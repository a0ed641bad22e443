#include <facetrack/tools/common/draw.h>

#include <opencv2/imgproc.hpp>

#include <facetrack/core/frontal_raster.h>

namespace facetrack {
namespace {

cv::Point2f ToPoint(const Eigen::Vector2d& p) {
  return cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y()));
}

}  // namespace

void DrawWireframe(const Eigen::Matrix3Xd& shape, const std::vector<Eigen::Vector3i>& triangles, const Pose& pose,
                   const Camera& camera, const cv::Scalar& color, bool front_only, cv::Mat* image) {
  const PoseCamera<double> view(pose.data(), camera);
  std::vector<bool> front(triangles.size(), true);
  if (front_only) front = FrontFacingTriangles(shape, triangles, view.rotation, view.Viewer());
  constexpr int kShift = 4;  // Sub-pixel line ends.
  constexpr double kScale = 1 << kShift;
  for (size_t t = 0; t < triangles.size(); ++t) {
    if (!front[t]) continue;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d a = view.Project(shape.col(triangles[t][k]));
      const Eigen::Vector2d b = view.Project(shape.col(triangles[t][(k + 1) % 3]));
      cv::line(*image, cv::Point(cvRound(a.x() * kScale), cvRound(a.y() * kScale)),
               cv::Point(cvRound(b.x() * kScale), cvRound(b.y() * kScale)), color, 1, cv::LINE_AA, kShift);
    }
  }
}

void DrawPoseAxes(const Pose& pose, const Camera& camera, double length, cv::Mat* image) {
  const PoseCamera<double> view(pose.data(), camera);
  const cv::Point2f origin = ToPoint(view.Project(Eigen::Vector3d::Zero()));
  const cv::Scalar colors[3] = {cv::Scalar(0, 0, 255), cv::Scalar(0, 200, 0), cv::Scalar(255, 0, 0)};
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Vector3d end = length * Eigen::Vector3d::Unit(axis);
    cv::arrowedLine(*image, origin, ToPoint(view.Project(end)), colors[axis], 2, cv::LINE_AA, 0, 0.15);
  }
}

cv::Mat ToBgr8(const cv::Mat& image) {
  cv::Mat eight;
  if (image.depth() == CV_16U) {
    image.convertTo(eight, CV_8U, 1.0 / 257.0);
  } else if (image.depth() == CV_32F || image.depth() == CV_64F) {
    image.convertTo(eight, CV_8U, 255.0);
  } else {
    eight = image;
  }
  cv::Mat bgr;
  if (eight.channels() == 1) {
    cv::cvtColor(eight, bgr, cv::COLOR_GRAY2BGR);
  } else if (eight.channels() == 4) {
    cv::cvtColor(eight, bgr, cv::COLOR_BGRA2BGR);
  } else {
    bgr = eight.clone();
  }
  return bgr;
}

}  // namespace facetrack
