#include <facetrack/test/catch.h>  // First: see the header.

#include <cmath>
#include <memory>

#include <facetrack/core/camera.h>
#include <facetrack/solvers/template_cost.h>
#include <facetrack/test/gradient_check.h>

namespace {

const facetrack::Camera kWeak = facetrack::Camera::WeakPerspective();
const facetrack::Camera kOffCentre = facetrack::Camera::Pinhole(610.0, 590.0, 300.0, 250.0);

}  // namespace

TEST_CASE("TemplateCost has the Jacobian of finite differences", "[solvers][cost]") {
  cv::Mat image(200, 200, CV_32FC1);
  for (int y = 0; y < 200; ++y) {
    for (int x = 0; x < 200; ++x) image.at<float>(y, x) = 100.0f + 50.0f * std::sin(x * 0.07f) * std::cos(y * 0.05f);
  }
  std::vector<Eigen::Vector3d> points = {{0.1, 0.2, 0.05}, {-0.3, 0.1, 0.0}, {0.25, -0.35, 0.1}, {0.0, 0.0, 0.2}};
  facetrack::ZssdNormalization norm{100.0, 98.0, 5000.0};
  for (const facetrack::Camera& camera : {kWeak, kOffCentre}) {
    std::unique_ptr<ceres::CostFunction> cost(
        facetrack::TemplateCost::Create(image, points, {120.0, 80.0, 95.0, 110.0}, norm, camera));
    const double pose[6] = {0.1, -0.2, 0.05, 150.13, 100.37, 95.71};  // Off the pixel grid.
    const double depth_gain[1] = {1.07};
    std::string log;
    const bool agrees = facetrack::test::JacobiansAgree(cost.get(), {pose, depth_gain}, &log);
    INFO(camera.Describe() << "\n" << log);
    CHECK(agrees);
  }
}

TEST_CASE("TemplateCost weights scale each residual and keep the Jacobian right", "[solvers][cost]") {
  cv::Mat image(200, 200, CV_32FC1);
  for (int y = 0; y < 200; ++y) {
    for (int x = 0; x < 200; ++x) image.at<float>(y, x) = 100.0f + 50.0f * std::sin(x * 0.07f) * std::cos(y * 0.05f);
  }
  const std::vector<Eigen::Vector3d> points = {{0.1, 0.2, 0.05}, {-0.3, 0.1, 0.0}, {0.25, -0.35, 0.1}};
  const std::vector<double> intensities = {120.0, 80.0, 95.0};
  const std::vector<double> weights = {1.0, 0.5, 0.25};
  const facetrack::ZssdNormalization norm{100.0, 98.0, 5000.0};
  std::unique_ptr<ceres::CostFunction> plain(facetrack::TemplateCost::Create(image, points, intensities, norm, kWeak));
  std::unique_ptr<ceres::CostFunction> weighted(
      facetrack::TemplateCost::Create(image, points, intensities, norm, kWeak, weights));
  const double pose[6] = {0.1, -0.2, 0.05, 150.13, 100.37, 95.71};
  const double depth_gain[1] = {1.07};
  const double* params[] = {pose, depth_gain};
  double r_plain[3], r_weighted[3];
  REQUIRE(plain->Evaluate(params, r_plain, nullptr));
  REQUIRE(weighted->Evaluate(params, r_weighted, nullptr));
  for (int i = 0; i < 3; ++i) {
    CHECK(std::abs(r_plain[i]) > 1e-3);  // A residual that can show the weight.
    CHECK(r_weighted[i] == Approx(weights[i] * r_plain[i]));
  }
  std::string log;
  const bool agrees = facetrack::test::JacobiansAgree(weighted.get(), {pose, depth_gain}, &log);
  INFO(log);
  CHECK(agrees);
}
