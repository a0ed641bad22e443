#include <facetrack/test/catch.h>  // First: see the header.

#include <facetrack/solvers/robust_residual.h>

#include <cmath>
#include <memory>

#include <ceres/jet.h>

#include <facetrack/core/pose.h>
#include <facetrack/solvers/point_registration_cost.h>
#include <facetrack/solvers/solve.h>
#include <facetrack/solvers/template_cost.h>
#include <facetrack/test/gradient_check.h>

namespace {

using facetrack::RobustLoss;

const facetrack::Camera kPinhole = facetrack::Camera::Pinhole(610.0, 590.0, 300.0, 250.0);

RobustLoss Loss(RobustLoss::Kind kind, double scale) {
  RobustLoss loss;
  loss.kind = kind;
  loss.scale = scale;
  return loss;
}

// 60 points of a head-sized cloud.
std::vector<Eigen::Vector3d> Cloud() {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 60; ++i) {
    points.emplace_back(0.5 * std::sin(i * 1.3), 0.6 * std::cos(i * 0.7), 0.2 * std::sin(i * 2.1));
  }
  return points;
}

}  // namespace

TEST_CASE("A robust factor squares to its loss and is 1 at a perfect fit", "[solvers][robust]") {
  const double b = 0.5;
  for (double r : {0.0, 1e-5, 0.1, 0.5, 2.0, 40.0}) {
    const double s = r * r;
    const double cauchy = facetrack::CauchyFactor(s, b);
    const double gm = facetrack::GemanMcClureFactor(s, b);
    INFO("r = " << r);
    CHECK(cauchy * cauchy * s == Approx(b * b * std::log1p(s / (b * b))).margin(1e-15));
    CHECK(gm * gm * s == Approx(s / (1.0 + s / (b * b))).margin(1e-15));
  }
  CHECK(facetrack::CauchyFactor(0.0, b) == 1.0);
  CHECK(facetrack::GemanMcClureFactor(0.0, b) == 1.0);
  CHECK(Loss(RobustLoss::Kind::kNone, b).Factor(25.0) == 1.0);
  // Far points: Cauchy's residual keeps growing (slowly), Geman-McClure's stops at the scale.
  CHECK(std::sqrt(1e4) * facetrack::CauchyFactor(1e4, b) > 2.0 * b);
  CHECK(std::sqrt(1e4) * facetrack::GemanMcClureFactor(1e4, b) < 1.0001 * b);
  // The derivative of f(r^2) r at r = 0 is 1 (finite: automatic differentiation stays exact).
  using Jet = ceres::Jet<double, 1>;
  const Jet r(0.0, 0);
  for (RobustLoss::Kind kind : {RobustLoss::Kind::kCauchy, RobustLoss::Kind::kGemanMcClure}) {
    const Jet scaled = Loss(kind, b).Factor(r * r) * r;
    CHECK(scaled.v[0] == Approx(1.0));
  }
}

TEST_CASE("PointSetRegistrationCost and TemplateCost with a robust loss have the Jacobian of finite differences",
          "[solvers][robust]") {
  const double pose[6] = {0.1, -0.2, 0.05, 150.0, 320.0, 240.0};
  const std::vector<Eigen::Vector3d> vertices = {{0.2, 0.3, 0.1}, {-0.4, 0.1, 0.0}, {0.0, -0.5, 0.2}};
  // Residuals from about the scale to far beyond it.
  const std::vector<Eigen::Vector2d> tracked = {{352.0, 277.0}, {258.0, 252.0}, {322.0, 318.0}};
  cv::Mat image(200, 200, CV_32FC1);
  for (int y = 0; y < 200; ++y) {
    for (int x = 0; x < 200; ++x) image.at<float>(y, x) = 100.0f + 50.0f * std::sin(x * 0.07f) * std::cos(y * 0.05f);
  }
  const facetrack::ZssdNormalization norm{100.0, 98.0, 5000.0};
  const double template_pose[6] = {0.1, -0.2, 0.05, 150.13, 100.37, 95.71};
  const double depth_gain[1] = {1.07};
  for (RobustLoss::Kind kind : {RobustLoss::Kind::kCauchy, RobustLoss::Kind::kGemanMcClure}) {
    INFO("loss " << static_cast<int>(kind));
    std::string log;
    std::unique_ptr<ceres::CostFunction> points(
        facetrack::PointSetRegistrationCost::Create(vertices, tracked, kPinhole, Loss(kind, 2.0)));
    CHECK(facetrack::test::JacobiansAgree(points.get(), {pose}, &log));
    std::unique_ptr<ceres::CostFunction> templ(
        facetrack::TemplateCost::Create(image, {{0.1, 0.2, 0.05}, {-0.3, 0.1, 0.0}, {0.25, -0.35, 0.1}},
                                        {120.0, 80.0, 95.0}, norm, kPinhole, {}, Loss(kind, 0.1)));
    CHECK(facetrack::test::JacobiansAgree(templ.get(), {template_pose, depth_gain}, &log));
    INFO(log);
  }
}

TEST_CASE("A robust point registration keeps the pose when a third of the points move with an occluder",
          "[solvers][robust]") {
  const facetrack::Pose truth(0.2, -0.3, 0.1, 140.0, 300.0, 250.0);
  const std::vector<Eigen::Vector3d> vertices = Cloud();
  std::vector<Eigen::Vector2d> tracked;
  for (size_t i = 0; i < vertices.size(); ++i) {
    Eigen::Vector2d p = facetrack::PoseCamera<double>(truth.data(), kPinhole).Project(vertices[i]);
    p += 0.1 * Eigen::Vector2d(std::sin(i * 3.7), std::cos(i * 5.1));  // Lucas-Kanade's own error.
    if (i % 3 == 0) p += Eigen::Vector2d(4.0, -1.0);                   // Carried along by the occluder.
    tracked.push_back(p);
  }
  auto fit = [&](const RobustLoss& loss) {
    facetrack::Pose pose = truth;  // The tracker starts from the last frame's pose.
    ceres::Problem problem;
    problem.AddResidualBlock(facetrack::PointSetRegistrationCost::Create(vertices, tracked, kPinhole, loss), nullptr,
                             pose.data());
    REQUIRE(facetrack::Solve(facetrack::SolveOptions{20, 1e-8}, &problem).usable);
    return pose;
  };
  const facetrack::Pose least_squares = fit(RobustLoss());
  const facetrack::Pose cauchy = fit(Loss(RobustLoss::Kind::kCauchy, 0.5));
  // Least squares moves a third of the way with the occluder; Cauchy's loss
  // at 0.5 px leaves it within a tenth of a pixel.
  CHECK(std::abs(least_squares.tx() - truth.tx()) > 1.0);
  CHECK(std::abs(cauchy.tx() - truth.tx()) < 0.15);
  CHECK(std::abs(cauchy.ty() - truth.ty()) < 0.15);
  for (int k = 0; k < 3; ++k) CHECK(std::abs(cauchy.params[k] - truth.params[k]) < 0.2 * facetrack::kRadiansPerDegree);
}
