#include <facetrack/test/catch.h>  // First: see the header.

#include <facetrack/solvers/eyebrow_cost.h>

#include <cmath>
#include <memory>

#include <facetrack/test/gradient_check.h>

TEST_CASE("EyebrowCost has the Jacobian of finite differences", "[solvers][cost]") {
  cv::Mat image(30, 30, CV_32FC1);
  for (int y = 0; y < 30; ++y) {
    for (int x = 0; x < 30; ++x) image.at<float>(y, x) = 100.0f + 60.0f * std::sin(0.3f * x) * std::cos(0.4f * y);
  }
  std::vector<cv::Mat> templates;
  for (int i = 0; i < 3; ++i) templates.push_back(image(cv::Rect(3 + 8 * i, 10, 7, 9)).clone());
  const std::vector<Eigen::Vector2d> centres = {{6.0, 14.0}, {14.0, 13.0}, {22.0, 14.0}};
  std::unique_ptr<ceres::CostFunction> cost(facetrack::EyebrowCost::Create(image, centres, templates, 4.0));
  const double displacement[3] = {0.37, -0.61, 0.23};  // Off the pixel grid, bent.
  std::string log;
  const bool agrees = facetrack::test::JacobiansAgree(cost.get(), {displacement}, &log);
  INFO(log);
  CHECK(agrees);
}
