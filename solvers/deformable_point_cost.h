#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <vector>

#include <facetrack/core/camera.h>
#include <facetrack/core/pose.h>

namespace facetrack {

// Registration residual of one model vertex that may deform, against a 2D
// observation (a landmark or a tracked point): the vertex is
// g = g0 + B * c (thesis eq. 5 restricted to the free units, B holding their
// displacement vectors for this vertex as columns), projected with the pose
// (eq. 4, 6, 19) through `camera` (core/camera.h).
// Parameter blocks: pose (6): [rx, ry, rz, s, tx, ty], see docs/conventions.md;
// coefficients (K): the free units' parameters, in the order of B's columns.
// Residuals (2): projected vertex minus the observation, pixels (u, v).
class DeformablePointCost {
 public:
  DeformablePointCost(const Eigen::Vector3d& base_vertex, const Eigen::Matrix3Xd& basis,
                      const Eigen::Vector2d& observed_px, const Camera& camera)
      : base_vertex_(base_vertex), basis_(basis), observed_px_(observed_px), camera_(camera) {}

  template <typename T>
  bool operator()(T const* const* parameters, T* residual) const {
    const T* pose = parameters[0];
    const T* coefficients = parameters[1];
    Eigen::Matrix<T, 3, 1> g = base_vertex_.cast<T>();
    for (Eigen::Index k = 0; k < basis_.cols(); ++k) {
      g += basis_.col(k).cast<T>() * coefficients[k];  // eq. 5
    }
    const Eigen::Matrix<T, 2, 1> projected = PoseCamera<T>(pose, camera_).Project(g);
    residual[0] = projected.x() - T(observed_px_.x());
    residual[1] = projected.y() - T(observed_px_.y());
    return true;
  }

  // Ownership passes to the ceres::Problem. basis has K >= 1 columns.
  static ceres::CostFunction* Create(const Eigen::Vector3d& base_vertex, const Eigen::Matrix3Xd& basis,
                                     const Eigen::Vector2d& observed_px, const Camera& camera) {
    constexpr int kStride = 8;  // Jet width of the dynamic autodiff.
    auto* cost = new ceres::DynamicAutoDiffCostFunction<DeformablePointCost, kStride>(
        new DeformablePointCost(base_vertex, basis, observed_px, camera));
    cost->AddParameterBlock(Pose::kSize);
    cost->AddParameterBlock(static_cast<int>(basis.cols()));
    cost->SetNumResiduals(2);
    return cost;
  }

 private:
  const Eigen::Vector3d base_vertex_;
  const Eigen::Matrix3Xd basis_;
  const Eigen::Vector2d observed_px_;
  const Camera camera_;
};

// A zero-mean Gaussian prior on deformation coefficients: residual k is
// coefficients[k] / stddev[k]. Keeps an under-determined shape fit plausible.
// Parameter block: coefficients (K). Residuals (K): unitless.
class CoefficientPriorCost : public ceres::CostFunction {
 public:
  explicit CoefficientPriorCost(const Eigen::VectorXd& stddev) : inverse_stddev_(stddev.cwiseInverse()) {
    set_num_residuals(static_cast<int>(stddev.size()));
    mutable_parameter_block_sizes()->push_back(static_cast<int32_t>(stddev.size()));
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::Index k = inverse_stddev_.size();
    for (Eigen::Index i = 0; i < k; ++i) residuals[i] = parameters[0][i] * inverse_stddev_[i];
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> j(jacobians[0], k, k);
      j = inverse_stddev_.asDiagonal();
    }
    return true;
  }

 private:
  const Eigen::VectorXd inverse_stddev_;
};

}  // namespace facetrack
