#include <facetrack/test/catch.h>  // First: see the header.

#include <facetrack/solvers/deformable_point_cost.h>

#include <memory>

#include <facetrack/core/pose.h>
#include <facetrack/solvers/solve.h>
#include <facetrack/test/gradient_check.h>

namespace {

Eigen::Matrix3Xd Basis() {
  Eigen::Matrix3Xd b(3, 2);
  b << 0.0, 0.1, 0.3, 0.0, -0.05, 0.2;
  return b;
}

}  // namespace

TEST_CASE("DeformablePointCost has the Jacobian of finite differences", "[solvers]") {
  for (const facetrack::Camera& camera :
       {facetrack::Camera::WeakPerspective(), facetrack::Camera::Pinhole(610.0, 590.0, 300.0, 250.0)}) {
    std::unique_ptr<ceres::CostFunction> cost(
        facetrack::DeformablePointCost::Create({0.2, 0.3, 0.1}, Basis(), {330.0, 215.0}, camera));
    const double pose[6] = {0.1, -0.2, 0.05, 150.0, 320.0, 240.0};  // generic, not a symmetric point
    const double coefficients[2] = {0.3, -0.4};
    std::string log;
    const bool agrees = facetrack::test::JacobiansAgree(cost.get(), {pose, coefficients}, &log);
    INFO(camera.Describe() << "\n" << log);
    CHECK(agrees);
  }
}

TEST_CASE("CoefficientPriorCost has the Jacobian of finite differences", "[solvers]") {
  facetrack::CoefficientPriorCost cost(Eigen::Vector3d(0.5, 2.0, 0.1));
  const double c[3] = {0.2, -1.0, 0.05};
  std::string log;
  CHECK(facetrack::test::JacobiansAgree(&cost, {c}, &log));
  double residuals[3];
  const double* params[] = {c};
  REQUIRE(cost.Evaluate(params, residuals, nullptr));
  CHECK(residuals[1] == Approx(-0.5));
}

TEST_CASE("Solve recovers a pose from projected points", "[solvers]") {
  const facetrack::Pose truth(0.2, -0.3, 0.1, 140.0, 300.0, 250.0);
  facetrack::Pose pose(0.0, 0.0, 0.0, 120.0, 310.0, 240.0);  // About 15 degrees and 10 px off.
  double coefficients[1] = {0.0};
  ceres::Problem problem;
  const Eigen::Matrix3Xd no_basis = Eigen::Matrix3Xd::Zero(3, 1);
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector3d g(0.5 * std::sin(i * 1.3), 0.6 * std::cos(i * 0.7), 0.2 * std::sin(i * 2.1));
    problem.AddResidualBlock(
        facetrack::DeformablePointCost::Create(g, no_basis, facetrack::ProjectWeakPerspective(truth, g),
                                               facetrack::Camera::WeakPerspective()),
        nullptr, pose.data(), coefficients);
  }
  problem.SetParameterBlockConstant(coefficients);
  facetrack::SolveOptions options;
  options.max_iterations = 20;
  const facetrack::SolveSummary summary = facetrack::Solve(options, &problem);
  INFO(summary.message);
  CHECK(summary.usable);
  for (int k = 0; k < 3; ++k) CHECK(pose.params[k] == Approx(truth.params[k]).margin(1e-6));
  for (int k = 3; k < 6; ++k) CHECK(pose.params[k] == Approx(truth.params[k]).margin(1e-4));
  CHECK(summary.final_cost < 1e-10);
}

TEST_CASE("SolveOptions::Check rejects absurd values", "[solvers]") {
  facetrack::SolveOptions options;
  std::string error;
  CHECK(options.Check(&error));
  options.max_iterations = 0;
  CHECK_FALSE(options.Check(&error));
  CHECK(error.find("max_iterations") != std::string::npos);
  options.max_iterations = 10;
  options.function_tolerance = -1.0;
  CHECK_FALSE(options.Check(&error));
}
