#pragma once

#include <cmath>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Core>

#include <facetrack/core/camera.h>
#include <facetrack/core/pose.h>
#include <facetrack/core/scalar.h>
#include <facetrack/solvers/robust_residual.h>

namespace facetrack {

// Optical-flow registration residual for one tracked vertex (thesis eq. 20,
// per point). Parameter block pose (6): [rx, ry, rz, s, tx, ty], see
// docs/conventions.md. Residuals (2): projected model vertex minus the point
// that optical flow tracked, pixels (u, v). camera: the one
// the pose projects through (core/camera.h).
class PointRegistrationCost {
 public:
  PointRegistrationCost(const Eigen::Vector3d& vertex, const Eigen::Vector2d& tracked_px, const Camera& camera)
      : vertex_(vertex), tracked_px_(tracked_px), camera_(camera) {}

  template <typename T>
  bool operator()(const T* const pose, T* residual) const {
    const Eigen::Matrix<T, 2, 1> projected =
        PoseCamera<T>(pose, camera_).Project(Eigen::Matrix<T, 3, 1>(vertex_.cast<T>()));
    residual[0] = projected.x() - T(tracked_px_.x());
    residual[1] = projected.y() - T(tracked_px_.y());
    return true;
  }

  // Ownership passes to the ceres::Problem.
  static ceres::CostFunction* Create(const Eigen::Vector3d& vertex, const Eigen::Vector2d& tracked_px,
                                     const Camera& camera) {
    return new ceres::AutoDiffCostFunction<PointRegistrationCost, 2, 6>(
        new PointRegistrationCost(vertex, tracked_px, camera));
  }

 private:
  const Eigen::Vector3d vertex_;  // By value, never a reference into caller data.
  const Eigen::Vector2d tracked_px_;
  const Camera camera_;
};

// The per-point residuals of PointRegistrationCost for a whole set of
// points in one cost function (residuals 2N, pose (6)): the same problem as N
// blocks, but Ceres evaluates one block instead of N (28 % faster in
// facetrack-solver-bench, docs/solver_benchmark.md). loss: a robust loss on
// each point's distance, pixels (solvers/robust_residual.h); none: least
// squares.
class PointSetRegistrationCost {
 public:
  PointSetRegistrationCost(std::vector<Eigen::Vector3d> vertices, std::vector<Eigen::Vector2d> tracked_px,
                           const Camera& camera, const RobustLoss& loss = RobustLoss())
      : vertices_(std::move(vertices)), tracked_px_(std::move(tracked_px)), camera_(camera), loss_(loss) {}

  template <typename T>
  bool operator()(const T* const pose, T* residual) const {
    const PoseCamera<T> view(pose, camera_);
    for (size_t i = 0; i < vertices_.size(); ++i) {
      const Eigen::Matrix<T, 2, 1> projected = view.Project(Eigen::Matrix<T, 3, 1>(vertices_[i].cast<T>()));
      T du = projected.x() - T(tracked_px_[i].x());  // eq. 20, per point
      T dv = projected.y() - T(tracked_px_[i].y());
      if (loss_.active()) {
        const T factor = loss_.Factor(du * du + dv * dv);
        du *= factor;
        dv *= factor;
      }
      residual[2 * i] = du;
      residual[2 * i + 1] = dv;
    }
    return true;
  }

  static ceres::CostFunction* Create(std::vector<Eigen::Vector3d> vertices, std::vector<Eigen::Vector2d> tracked_px,
                                     const Camera& camera, const RobustLoss& loss = RobustLoss()) {
    const int residuals = 2 * static_cast<int>(vertices.size());
    return new ceres::AutoDiffCostFunction<PointSetRegistrationCost, ceres::DYNAMIC, 6>(
        new PointSetRegistrationCost(std::move(vertices), std::move(tracked_px), camera, loss), residuals);
  }

 private:
  const std::vector<Eigen::Vector3d> vertices_;
  const std::vector<Eigen::Vector2d> tracked_px_;
  const Camera camera_;
  const RobustLoss loss_;
};

// The thesis's own form of the registration (eq. 20, 21): one residual, the
// sum over all points of the distance between the projected vertex and its
// tracked point, so that E = r^2 is the squared summed distance. Parameter
// block pose (6). Residuals (1): pixels.
//
// A distance has no derivative at zero (autodiff of the norm of a zero vector
// gives NaN); a point exactly on its target contributes 0 with a zero
// gradient (a subgradient of the norm).
class SummedDistanceCost {
 public:
  SummedDistanceCost(std::vector<Eigen::Vector3d> vertices, std::vector<Eigen::Vector2d> tracked_px,
                     const Camera& camera)
      : vertices_(std::move(vertices)), tracked_px_(std::move(tracked_px)), camera_(camera) {}

  template <typename T>
  bool operator()(const T* const pose, T* residual) const {
    const PoseCamera<T> view(pose, camera_);
    T sum(0.0);
    for (size_t i = 0; i < vertices_.size(); ++i) {
      const Eigen::Matrix<T, 2, 1> d =
          view.Project(Eigen::Matrix<T, 3, 1>(vertices_[i].cast<T>())) - tracked_px_[i].cast<T>();
      const T squared = d.squaredNorm();
      if (ScalarValue(squared) > 1e-24) {
        using std::sqrt;
        sum += sqrt(squared);  // eq. 20
      }
    }
    residual[0] = sum;
    return true;
  }

  static ceres::CostFunction* Create(std::vector<Eigen::Vector3d> vertices, std::vector<Eigen::Vector2d> tracked_px,
                                     const Camera& camera) {
    return new ceres::AutoDiffCostFunction<SummedDistanceCost, 1, 6>(
        new SummedDistanceCost(std::move(vertices), std::move(tracked_px), camera));
  }

 private:
  const std::vector<Eigen::Vector3d> vertices_;
  const std::vector<Eigen::Vector2d> tracked_px_;
  const Camera camera_;
};

}  // namespace facetrack
