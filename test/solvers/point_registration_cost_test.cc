#include <facetrack/test/catch.h>  // First: see the header.

#include <cmath>
#include <memory>

#include <facetrack/core/camera.h>
#include <facetrack/core/pose.h>
#include <facetrack/solvers/point_registration_cost.h>
#include <facetrack/test/gradient_check.h>

using facetrack::Pose;

namespace {

const facetrack::Camera kWeak = facetrack::Camera::WeakPerspective();
// A pinhole whose principal point is away from the poses' origins, with
// unequal focal lengths: every term of the projection is exercised.
const facetrack::Camera kOffCentre = facetrack::Camera::Pinhole(610.0, 590.0, 300.0, 250.0);

bool GradientAgrees(ceres::CostFunction* cost, const double* pose) {
  std::string log;
  const bool agrees = facetrack::test::JacobiansAgree(cost, {pose}, &log);
  if (!agrees) WARN(log);
  return agrees;
}

}  // namespace

TEST_CASE(
    "PointRegistrationCost, PointSetRegistrationCost and SummedDistanceCost have the Jacobian of finite differences",
    "[solvers][cost]") {
  const double pose[6] = {0.1, -0.2, 0.05, 150.0, 320.0, 240.0};  // generic, not a symmetric point
  for (const facetrack::Camera& camera : {kWeak, kOffCentre}) {
    INFO(camera.Describe());
    std::unique_ptr<ceres::CostFunction> point(
        facetrack::PointRegistrationCost::Create({0.2, 0.3, 0.1}, {330.0, 215.0}, camera));
    CHECK(GradientAgrees(point.get(), pose));
    std::vector<Eigen::Vector3d> vertices = {{0.2, 0.3, 0.1}, {-0.4, 0.1, 0.0}, {0.0, -0.5, 0.2}};
    std::vector<Eigen::Vector2d> tracked = {{330.0, 215.0}, {250.0, 230.0}, {322.0, 318.0}};
    std::unique_ptr<ceres::CostFunction> summed(facetrack::SummedDistanceCost::Create(vertices, tracked, camera));
    CHECK(GradientAgrees(summed.get(), pose));
    std::unique_ptr<ceres::CostFunction> set(facetrack::PointSetRegistrationCost::Create(vertices, tracked, camera));
    CHECK(GradientAgrees(set.get(), pose));
  }
}

TEST_CASE("PointSetRegistrationCost gives each point's PointRegistrationCost residuals", "[solvers][cost]") {
  const double pose[6] = {0.1, -0.2, 0.05, 150.0, 320.0, 240.0};
  const std::vector<Eigen::Vector3d> vertices = {{0.2, 0.3, 0.1}, {-0.4, 0.1, 0.0}, {0.0, -0.5, 0.2}};
  const std::vector<Eigen::Vector2d> tracked = {{330.0, 215.0}, {250.0, 230.0}, {322.0, 318.0}};
  double together[6];
  facetrack::PointSetRegistrationCost(vertices, tracked, kWeak)(pose, together);
  for (size_t i = 0; i < vertices.size(); ++i) {
    double alone[2];
    facetrack::PointRegistrationCost(vertices[i], tracked[i], kWeak)(pose, alone);
    CHECK(together[2 * i] == alone[0]);
    CHECK(together[2 * i + 1] == alone[1]);
  }
}

TEST_CASE("SummedDistanceCost stays finite when a point sits exactly on its target", "[solvers][cost]") {
  const double pose[6] = {0.0, 0.0, 0.0, 100.0, 300.0, 200.0};
  const Eigen::Vector3d v(0.1, 0.2, 0.0);
  const Eigen::Vector2d exact = facetrack::ProjectWeakPerspective(Pose::FromArray(pose), v);
  std::unique_ptr<ceres::CostFunction> cost(facetrack::SummedDistanceCost::Create(
      {v, Eigen::Vector3d(0.3, 0.0, 0.0)}, {exact, Eigen::Vector2d(335, 205)}, kWeak));
  double residual = 0.0, jacobian[6];
  double* jacobians[] = {jacobian};
  const double* params[] = {pose};
  REQUIRE(cost->Evaluate(params, &residual, jacobians));
  CHECK(std::isfinite(residual));
  for (double j : jacobian) CHECK(std::isfinite(j));
  CHECK(residual == Approx(std::hypot(5.0, 5.0)));
}
