#pragma once

#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Core>
#include <glog/logging.h>
#include <opencv2/core.hpp>

#include <facetrack/core/image_sampling.h>
#include <facetrack/core/camera.h>
#include <facetrack/core/pose.h>
#include <facetrack/solvers/robust_residual.h>
#include <facetrack/solvers/zssd_normalization.h>

namespace facetrack {

// Template residuals of the head tracker (thesis eq. 24, 30): for each
// template point x_i (a 3D point on the model), the zero-mean template
// intensity minus the zero-mean image intensity at the projected point,
// divided by sqrt(v) (eq. 28, 30), times the point's weight (1 when no
// weights are given; docs/decisions.md, "Expression points weighted"), then
// through a robust loss (none: the thesis's least squares;
// docs/robust_fitting.md) whose scale is in the residual's units.
// Parameter blocks: pose (6): [rx, ry, rz,
// s, tx, ty]; depth gain (1): multiplies the points' z before projection,
// unitless, 1 for the model as it is (lets a wrong initial scale, which
// mis-states the model's depth relative to its width, be corrected; see
// docs/decisions.md). Residuals (N, one per point): unitless.
//
// The image is one float channel (CV_32FC1), sampled bilinearly with the
// position's derivative (core/image_sampling.h); points projected outside
// the image take the border value.
class TemplateCost {
 public:
  // The image is held by reference (a cv::Mat header shares its pixels): it
  // must outlive the solve. points and intensities have one entry per point,
  // and so do weights unless empty.
  TemplateCost(const cv::Mat& image, std::vector<Eigen::Vector3d> points, std::vector<double> template_intensities,
               const ZssdNormalization& normalization, const Camera& camera, std::vector<double> weights = {},
               const RobustLoss& loss = RobustLoss())
      : image_(image),
        points_(std::move(points)),
        template_(std::move(template_intensities)),
        weights_(std::move(weights)),
        norm_(normalization),
        inv_sqrt_v_(1.0 / std::sqrt(normalization.v)),
        camera_(camera),
        loss_(loss) {
    LOG_IF(FATAL, !weights_.empty() && weights_.size() != points_.size()) << "one weight per template point";
  }

  template <typename T>
  bool operator()(const T* const pose, const T* const depth_gain, T* residual) const {
    const PoseCamera<T> view(pose, camera_);
    for (size_t i = 0; i < points_.size(); ++i) {
      const Eigen::Matrix<T, 3, 1> g(T(points_[i].x()), T(points_[i].y()), T(points_[i].z()) * depth_gain[0]);
      const Eigen::Matrix<T, 2, 1> uv = view.Project(g);
      const T intensity = SampleBilinear(image_, uv.x(), uv.y());
      // eq. 30: [(I_T(x) - mean I_T) - g (I(W(x, a)) - mean I_{t-1})] / sqrt(v_{t-1}), g = image_gain.
      residual[i] =
          (T(template_[i] - norm_.template_mean) - T(norm_.image_gain) * (intensity - T(norm_.image_mean))) *
          T(inv_sqrt_v_);
      if (!weights_.empty()) residual[i] *= T(weights_[i]);
      if (loss_.active()) residual[i] *= loss_.Factor(residual[i] * residual[i]);
    }
    return true;
  }

  int num_points() const { return static_cast<int>(points_.size()); }

  // Ownership passes to the ceres::Problem.
  static ceres::CostFunction* Create(const cv::Mat& image, std::vector<Eigen::Vector3d> points,
                                     std::vector<double> template_intensities, const ZssdNormalization& normalization,
                                     const Camera& camera, std::vector<double> weights = {},
                                     const RobustLoss& loss = RobustLoss()) {
    const int n = static_cast<int>(points.size());
    return new ceres::AutoDiffCostFunction<TemplateCost, ceres::DYNAMIC, 6, 1>(
        new TemplateCost(image, std::move(points), std::move(template_intensities), normalization, camera,
                         std::move(weights), loss),
        n);
  }

 private:
  const cv::Mat image_;
  const std::vector<Eigen::Vector3d> points_;
  const std::vector<double> template_;
  const std::vector<double> weights_;  // Empty: every point 1.
  const ZssdNormalization norm_;
  const double inv_sqrt_v_;
  const Camera camera_;
  const RobustLoss loss_;
};

}  // namespace facetrack
