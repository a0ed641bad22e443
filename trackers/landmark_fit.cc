#include <facetrack/trackers/landmark_fit.h>

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>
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

// A unit the fit frees: a shape unit or an animation unit, and its prior.
struct FreeUnit {
  bool shape;
  int index;
  double stddev;
};

// The units of `names` (shape units or animation units) appended to *free.
bool ResolveUnits(const CandideModel& model, const std::vector<std::string>& names, double stddev, bool shape,
                  std::vector<FreeUnit>* free, std::string* error) {
  for (const std::string& name : names) {
    const int i = shape ? model.FindShapeUnit(name) : model.FindAnimationUnit(name);
    if (i < 0) {
      *error = std::string("landmark fit: the model has no ") + (shape ? "shape" : "animation") + " unit '" + name +
               "'";
      return false;
    }
    free->push_back({shape, i, stddev});
  }
  return true;
}

// Per vertex, the free units' displacement vectors as columns (3 x K).
std::vector<Eigen::Matrix3Xd> UnitBasis(const CandideModel& model, const std::vector<FreeUnit>& free) {
  std::vector<Eigen::Matrix3Xd> basis(model.NumVertices(), Eigen::Matrix3Xd::Zero(3, free.size()));
  for (size_t j = 0; j < free.size(); ++j) {
    const DeformationUnit& unit =
        free[j].shape ? model.shape_units[free[j].index] : model.animation_units[free[j].index];
    for (const auto& [vertex, delta] : unit.displacements) basis[vertex].col(static_cast<Eigen::Index>(j)) += delta;
  }
  return basis;
}

Eigen::VectorXd PriorStddev(const std::vector<FreeUnit>& free) {
  Eigen::VectorXd stddev(static_cast<Eigen::Index>(free.size()));
  for (size_t j = 0; j < free.size(); ++j) stddev[static_cast<Eigen::Index>(j)] = free[j].stddev;
  return stddev;
}

// The sum of squared distances of the correspondences' vertices of `shape`
// at `pose` to their landmarks, pixels squared.
double SquaredDistances(const Eigen::Matrix3Xd& shape, const Pose& pose, const Camera& camera,
                        const std::vector<Eigen::Vector2d>& landmarks) {
  const PoseCamera<double> projection(pose.data(), camera);
  double sum_sq = 0.0;
  for (const LandmarkCorrespondence& c : Ibug68ToCandide()) {
    sum_sq += (projection.Project(Eigen::Vector3d(shape.col(c.vertex))) - CorrespondencePoint(c, landmarks))
                  .squaredNorm();
  }
  return sum_sq;
}

// One view's residuals: each correspondence's vertex of `base` moved by the
// free units (`basis`), projected at `pose` against its landmark. Scaled by
// 1/sigma so that the prior is weighed in the same units (Huber's loss,
// where asked for, on the distance in pixels before that).
void AddViewResiduals(const Eigen::Matrix3Xd& base, const std::vector<Eigen::Matrix3Xd>& basis,
                      const std::vector<Eigen::Vector2d>& landmarks, const LandmarkFitOptions& options, double* pose,
                      double* coefficients, ceres::Problem* problem) {
  const double inv_sigma = 1.0 / options.landmark_stddev_px;
  for (const LandmarkCorrespondence& c : Ibug68ToCandide()) {
    ceres::LossFunction* robust = options.robust_loss_px > 0.0 ? new ceres::HuberLoss(options.robust_loss_px) : nullptr;
    problem->AddResidualBlock(DeformablePointCost::Create(base.col(c.vertex), basis[c.vertex],
                                                          CorrespondencePoint(c, landmarks), options.camera),
                              new ceres::ScaledLoss(robust, inv_sigma * inv_sigma, ceres::TAKE_OWNERSHIP), pose,
                              coefficients);
  }
  problem->SetParameterLowerBound(pose, Pose::kScale, 1e-6);
}

// The options' held angles of `pose` (hold_tilt: rx and ry; hold_rx: rx)
// kept at their start.
void HoldTilt(const LandmarkFitOptions& options, double* pose, ceres::Problem* problem) {
  if (options.hold_tilt) {
    problem->SetManifold(pose, new ceres::SubsetManifold(Pose::kSize, {Pose::kRx, Pose::kRy}));
  } else if (options.hold_rx) {
    problem->SetManifold(pose, new ceres::SubsetManifold(Pose::kSize, {Pose::kRx}));
  }
}

bool CheckViews(const CandideModel& model, const std::vector<LandmarkView>& views, const Eigen::VectorXd& base_shape,
                std::string* error) {
  if (views.empty()) {
    *error = "identity fit: no views";
    return false;
  }
  if (base_shape.size() != static_cast<Eigen::Index>(model.shape_units.size())) {
    *error = "identity fit: the base shape has " + std::to_string(base_shape.size()) + " entries, the model " +
             std::to_string(model.shape_units.size()) + " shape units";
    return false;
  }
  for (size_t v = 0; v < views.size(); ++v) {
    if (views[v].landmarks.size() != 68 ||
        views[v].animation.size() != static_cast<Eigen::Index>(model.animation_units.size())) {
      *error = "identity fit: view " + std::to_string(v) + " has " + std::to_string(views[v].landmarks.size()) +
               " landmarks (68 needed) and " + std::to_string(views[v].animation.size()) + " animation entries (" +
               std::to_string(model.animation_units.size()) + " needed)";
      return false;
    }
  }
  return true;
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
  std::vector<FreeUnit> free;
  if (!ResolveUnits(model, options.shape_units, options.shape_prior_stddev, true, &free, error) ||
      !ResolveUnits(model, options.animation_units, options.animation_prior_stddev, false, &free, error)) {
    return false;
  }
  const int k = static_cast<int>(free.size());
  if (k == 0) {
    *error = "landmark fit: no units to fit; give at least one shape or animation unit";
    return false;
  }
  const std::vector<Eigen::Matrix3Xd> basis = UnitBasis(model, free);

  Pose pose = start != nullptr ? *start : InitialPose(model, landmarks);
  Eigen::VectorXd coefficients = Eigen::VectorXd::Zero(k);
  ceres::Problem problem;
  AddViewResiduals(model.vertices, basis, landmarks, options, pose.data(), coefficients.data(), &problem);
  problem.AddResidualBlock(new CoefficientPriorCost(PriorStddev(free)), nullptr, coefficients.data());
  HoldTilt(options, pose.data(), &problem);

  fit->summary = Solve(options.solve, &problem);
  if (!fit->summary.usable) {
    *error = "landmark fit did not converge: " + fit->summary.message;
    return false;
  }
  fit->pose = pose;
  fit->shape = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.shape_units.size()));
  fit->animation = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.animation_units.size()));
  for (int j = 0; j < k; ++j) (free[j].shape ? fit->shape : fit->animation)[free[j].index] = coefficients[j];
  fit->rms_px = std::sqrt(SquaredDistances(model.Deform(fit->shape, fit->animation), pose, options.camera, landmarks) /
                          Ibug68ToCandide().size());
  return true;
}

bool FitIdentity(const CandideModel& model, const std::vector<LandmarkView>& views, const Eigen::VectorXd& base_shape,
                 const LandmarkFitOptions& options, IdentityFit* fit, std::string* error) {
  CHECK(fit != nullptr);
  CHECK(error != nullptr);
  if (!options.Check(error) || !CheckViews(model, views, base_shape, error)) return false;
  std::vector<FreeUnit> free;
  if (!ResolveUnits(model, options.shape_units, options.shape_prior_stddev, true, &free, error)) return false;
  if (free.empty()) {
    *error = "identity fit: no shape units to fit";
    return false;
  }
  const std::vector<Eigen::Matrix3Xd> basis = UnitBasis(model, free);
  // The shared coefficients are offsets from base_shape: its prior's centre.
  Eigen::VectorXd coefficients = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(free.size()));
  fit->poses.clear();
  for (const LandmarkView& view : views) fit->poses.push_back(view.pose);
  ceres::Problem problem;
  for (size_t v = 0; v < views.size(); ++v) {
    // Each view's vertices with the identity's other units and its own expression.
    AddViewResiduals(model.Deform(base_shape, views[v].animation), basis, views[v].landmarks, options,
                     fit->poses[v].data(), coefficients.data(), &problem);
  }
  problem.AddResidualBlock(new CoefficientPriorCost(PriorStddev(free)), nullptr, coefficients.data());
  HoldTilt(options, fit->poses[0].data(), &problem);

  fit->summary = Solve(options.solve, &problem);
  if (!fit->summary.usable) {
    *error = "identity fit did not converge: " + fit->summary.message;
    return false;
  }
  fit->shape = base_shape;
  for (size_t j = 0; j < free.size(); ++j) fit->shape[free[j].index] += coefficients[static_cast<Eigen::Index>(j)];
  double sum_sq = 0.0;
  for (size_t v = 0; v < views.size(); ++v) {
    sum_sq += SquaredDistances(model.Deform(fit->shape, views[v].animation), fit->poses[v], options.camera,
                               views[v].landmarks);
  }
  fit->rms_px = std::sqrt(sum_sq / (views.size() * Ibug68ToCandide().size()));
  return true;
}

bool FitViewPoses(const CandideModel& model, const std::vector<LandmarkView>& views, const LandmarkFitOptions& options,
                  std::vector<LandmarkFit>* fits, std::string* error) {
  CHECK(fits != nullptr);
  CHECK(error != nullptr);
  fits->clear();
  if (views.empty()) {
    *error = "view poses: no views";
    return false;
  }
  LandmarkFitOptions held = options;
  held.hold_tilt = true;
  for (size_t v = 0; v < views.size(); ++v) {
    LandmarkFit fit;
    if (!FitModelToLandmarks(model, views[v].landmarks, held, &fit, error, &views[v].pose)) {
      *error = "view " + std::to_string(v) + ": " + *error;
      return false;
    }
    fits->push_back(fit);
  }
  return true;
}

double MedianRollCorrection(const std::vector<Pose>& tracked, const std::vector<Pose>& fitted) {
  CHECK_EQ(tracked.size(), fitted.size());
  CHECK(!tracked.empty());
  std::vector<double> rz;
  for (size_t k = 0; k < tracked.size(); ++k) rz.push_back(fitted[k].rz() - tracked[k].rz());
  const size_t mid = rz.size() / 2;
  std::nth_element(rz.begin(), rz.begin() + mid, rz.end());
  if (rz.size() % 2 == 1) return rz[mid];
  return 0.5 * (rz[mid] + *std::max_element(rz.begin(), rz.begin() + mid));
}

}  // namespace facetrack
