#include <facetrack/test/catch.h>  // First: see the header.

#include <facetrack/solvers/focal_registration_cost.h>

#include <memory>

#include <facetrack/test/gradient_check.h>

TEST_CASE("FocalRegistrationCost has the Jacobian of finite differences", "[solvers]") {
  const facetrack::Camera camera = facetrack::Camera::Pinhole(600.0, 580.0, 300.0, 250.0);
  std::unique_ptr<ceres::CostFunction> cost(
      facetrack::FocalRegistrationCost::Create({0.2, 0.3, 0.1}, {330.0, 215.0}, camera));
  const double pose[6] = {0.1, -0.2, 0.05, 150.0, 360.0, 220.0};  // generic, not a symmetric point
  const double focal[1] = {655.0};
  const double offset[2] = {0.01, -0.02};
  std::string log;
  const bool agrees = facetrack::test::JacobiansAgree(cost.get(), {pose, focal, offset}, &log);
  INFO(log);
  CHECK(agrees);
}

TEST_CASE("FocalRegistrationCost is the camera's projection at its own focal length", "[solvers]") {
  const facetrack::Camera camera = facetrack::Camera::Pinhole(600.0, 580.0, 300.0, 250.0);
  const Eigen::Vector3d g(0.2, 0.3, 0.1);
  const double pose[6] = {0.1, -0.2, 0.05, 150.0, 360.0, 220.0};
  const double focal[1] = {600.0};
  const double offset[2] = {0.01, -0.02};
  double residual[2];
  facetrack::FocalRegistrationCost(g, Eigen::Vector2d::Zero(), camera)(pose, focal, offset, residual);
  const Eigen::Vector2d expected =
      facetrack::PoseCamera<double>(pose, camera).Project(g + Eigen::Vector3d(0.01, -0.02, 0.0));
  CHECK(residual[0] == Approx(expected.x()));
  CHECK(residual[1] == Approx(expected.y()));
}
