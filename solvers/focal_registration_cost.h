#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>

#include <facetrack/core/camera.h>

namespace facetrack {

// The focal estimate's residual (docs/camera.md): one rigid model point seen
// in one key frame, through a pinhole whose focal length is a parameter
// shared by every key frame, so that the perspective of several views
// decides it. Otherwise PointRegistrationCost (eq. 20, per point).
// Parameter blocks: pose (6): [rx, ry, rz, s, tx, ty] of the key frame, see
// docs/conventions.md; focal (1): fx, pixels (fy follows at the camera's
// fy / fx); offset (2): the point's shift in the model's x, y (model units),
// one per point and shared by the key frames, since the image point that
// was tracked is the model point only as far as the first frame's camera
// said. camera: the principal point and aspect (its fx is not used).
// Residuals (2): projected point minus the observed one, pixels (u, v).
class FocalRegistrationCost {
 public:
  FocalRegistrationCost(const Eigen::Vector3d& point, const Eigen::Vector2d& observed_px, const Camera& camera)
      : point_(point), observed_px_(observed_px), camera_(camera) {}

  template <typename T>
  bool operator()(const T* const pose, const T* const focal, const T* const offset, T* residual) const {
    const Eigen::Matrix<T, 3, 1> g(T(point_.x()) + offset[0], T(point_.y()) + offset[1], T(point_.z()));
    const Eigen::Matrix<T, 2, 1> projected = PoseCamera<T>(pose, camera_, focal[0]).Project(g);
    residual[0] = projected.x() - T(observed_px_.x());
    residual[1] = projected.y() - T(observed_px_.y());
    return true;
  }

  // Ownership passes to the ceres::Problem. camera: a pinhole.
  static ceres::CostFunction* Create(const Eigen::Vector3d& point, const Eigen::Vector2d& observed_px,
                                     const Camera& camera) {
    return new ceres::AutoDiffCostFunction<FocalRegistrationCost, 2, 6, 1, 2>(
        new FocalRegistrationCost(point, observed_px, camera));
  }

 private:
  const Eigen::Vector3d point_;
  const Eigen::Vector2d observed_px_;
  const Camera camera_;
};

}  // namespace facetrack
