#include <facetrack/trackers/landmark_fit.h>

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <cmath>

#include <facetrack/core/landmarks.h>
#include <facetrack/core/option_check.h>
#include <facetrack/solvers/deformable_point_cost.h>
#include <facetrack/solvers/solve.h>

namespace facetrack {

bool LandmarkFitOptions::Check(std::string* error) const {
  return OptionCheck("landmark fit", error)
             .Above("shape_prior_stddev", shape_prior_stddev, 0.0)
             .Above("animation_prior_stddev", animation_prior_stddev, 0.0)
             .Above("landmark_stddev_px", landmark_stddev_px, 0.0)
             .AtLeast("robust_loss_px", robust_loss_px, 0.0)
             .ok() &&
         solve.Check(error);
}

namespace {

// The start: the 2D similarity taking the model's eye corners (vertices 53,
// 56, 23, 20) to the landmarks' eye corners (36, 39, 42, 45).
Pose InitialPose(const CandideModel& model, const std::vector<Eigen::Vector2d>& pts) {
  const Eigen::Vector2d img_right_eye = 0.5 * (pts[36] + pts[39]);  // Subject's right: image left.
  const Eigen::Vector2d img_left_eye = 0.5 * (pts[42] + pts[45]);
  const Eigen::Vector3d model_right_eye = 0.5 * (model.vertices.col(53) + model.vertices.col(56));
  const Eigen::Vector3d model_left_eye = 0.5 * (model.vertices.col(23) + model.vertices.col(20));
  const Eigen::Vector2d d_img = img_left_eye - img_right_eye;
  const double model_distance = (model_left_eye - model_right_eye).head<2>().norm();
  const double s = d_img.norm() / model_distance;
  // Image v points down; rz > 0 turns the face counter-clockwise in the image.
  const double rz = std::atan2(-d_img.y(), d_img.x());
  Pose pose(0.0, 0.0, rz, s, 0.0, 0.0);
  const Eigen::Vector3d model_mid = 0.5 * (model_right_eye + model_left_eye);
  const Eigen::Vector2d projected_mid = ProjectWeakPerspective(pose, model_mid);
  const Eigen::Vector2d img_mid = 0.5 * (img_right_eye + img_left_eye);
  pose.params[Pose::kTx] = img_mid.x() - projected_mid.x();
  pose.params[Pose::kTy] = img_mid.y() - projected_mid.y();
  return pose;
}

}  // namespace

bool FitModelToLandmarks(const CandideModel& model, const std::vector<Eigen::Vector2d>& landmarks,
                         const LandmarkFitOptions& options, LandmarkFit* fit, std::string* error, const Pose* start) {
  CHECK(fit != nullptr);
  CHECK(error != nullptr);
  if (!options.Check(error)) return false;
  if (landmarks.size() != 68) {
    *error = "landmark fit needs the 68 iBUG landmarks, got " + std::to_string(landmarks.size());
    return false;
  }
  // The free units: (is_shape, index) and their prior.
  struct Free {
    bool shape;
    int index;
    double stddev;
  };
  std::vector<Free> free;
  for (const std::string& name : options.shape_units) {
    const int i = model.FindShapeUnit(name);
    if (i < 0) {
      *error = "landmark fit: the model has no shape unit '" + name + "'";
      return false;
    }
    free.push_back({true, i, options.shape_prior_stddev});
  }
  for (const std::string& name : options.animation_units) {
    const int i = model.FindAnimationUnit(name);
    if (i < 0) {
      *error = "landmark fit: the model has no animation unit '" + name + "'";
      return false;
    }
    free.push_back({false, i, options.animation_prior_stddev});
  }
  const int k = static_cast<int>(free.size());
  if (k == 0) {
    *error = "landmark fit: no units to fit; give at least one shape or animation unit";
    return false;
  }
  // Dense per-vertex basis of the free units (3 x K per vertex).
  std::vector<Eigen::Matrix3Xd> basis(model.NumVertices(), Eigen::Matrix3Xd::Zero(3, k));
  for (int j = 0; j < k; ++j) {
    const DeformationUnit& unit =
        free[j].shape ? model.shape_units[free[j].index] : model.animation_units[free[j].index];
    for (const auto& [vertex, delta] : unit.displacements) basis[vertex].col(j) += delta;
  }

  Pose pose = start != nullptr ? *start : InitialPose(model, landmarks);
  Eigen::VectorXd coefficients = Eigen::VectorXd::Zero(k);
  ceres::Problem problem;
  const double inv_sigma = 1.0 / options.landmark_stddev_px;
  for (const LandmarkCorrespondence& c : Ibug68ToCandide()) {
    // Scale the residual by 1/sigma so the prior is weighed in the same units
    // (Huber's loss, where asked for, on the distance in pixels before that).
    ceres::LossFunction* robust = options.robust_loss_px > 0.0 ? new ceres::HuberLoss(options.robust_loss_px) : nullptr;
    problem.AddResidualBlock(DeformablePointCost::Create(model.vertices.col(c.vertex), basis[c.vertex],
                                                         CorrespondencePoint(c, landmarks), options.camera),
                             new ceres::ScaledLoss(robust, inv_sigma * inv_sigma, ceres::TAKE_OWNERSHIP), pose.data(),
                             coefficients.data());
  }
  Eigen::VectorXd stddev(k);
  for (int j = 0; j < k; ++j) stddev[j] = free[j].stddev;
  problem.AddResidualBlock(new CoefficientPriorCost(stddev), nullptr, coefficients.data());
  problem.SetParameterLowerBound(pose.data(), Pose::kScale, 1e-6);
  if (options.hold_tilt)
    problem.SetManifold(pose.data(), new ceres::SubsetManifold(Pose::kSize, {Pose::kRx, Pose::kRy}));

  fit->summary = Solve(options.solve, &problem);
  if (!fit->summary.usable) {
    *error = "landmark fit did not converge: " + fit->summary.message;
    return false;
  }
  fit->pose = pose;
  fit->shape = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.shape_units.size()));
  fit->animation = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.animation_units.size()));
  for (int j = 0; j < k; ++j) (free[j].shape ? fit->shape : fit->animation)[free[j].index] = coefficients[j];

  const Eigen::Matrix3Xd g = model.Deform(fit->shape, fit->animation);
  double sum_sq = 0.0;
  for (const LandmarkCorrespondence& c : Ibug68ToCandide()) {
    sum_sq += (PoseCamera<double>(pose.data(), options.camera).Project(Eigen::Vector3d(g.col(c.vertex))) -
               CorrespondencePoint(c, landmarks))
                  .squaredNorm();
  }
  fit->rms_px = std::sqrt(sum_sq / Ibug68ToCandide().size());
  return true;
}

}  // namespace facetrack
