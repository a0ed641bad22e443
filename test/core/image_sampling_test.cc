#include <facetrack/test/catch.h>  // First: see the header.

#include <facetrack/core/image_sampling.h>

#include <ceres/jet.h>


using facetrack::SampleBilinear;

namespace {

// I(x, y) = a + b x + c y, exactly representable.
cv::Mat LinearImage(int type, double a, double b, double c, int width = 40, int height = 30) {
  cv::Mat image(height, width, type);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double v = a + b * x + c * y;
      if (type == CV_8UC1) {
        image.at<uint8_t>(y, x) = static_cast<uint8_t>(v);
      } else {
        image.at<float>(y, x) = static_cast<float>(v);
      }
    }
  }
  return image;
}

}  // namespace

TEST_CASE("Bilinear sampling is exact on a linear image, float and 8-bit", "[core][sampling]") {
  const cv::Mat f = LinearImage(CV_32FC1, 10.0, 1.5, -0.25);
  const cv::Mat u8 = LinearImage(CV_8UC1, 20.0, 2.0, 3.0);  // Values 20..175 fit 8 bits.
  for (double u : {0.0, 0.25, 7.5, 13.125, 38.99, 39.0}) {
    for (double v : {0.0, 0.5, 11.75, 28.5, 29.0}) {
      CHECK(SampleBilinear(f, u, v) == Approx(10.0 + 1.5 * u - 0.25 * v).margin(1e-4));
      CHECK(SampleBilinear(u8, u, v) == Approx(20.0 + 2.0 * u + 3.0 * v).margin(1e-9));
    }
  }
}

TEST_CASE("Bilinear sampling of a Jet carries the image gradient", "[core][sampling]") {
  using Jet = ceres::Jet<double, 2>;
  const cv::Mat f = LinearImage(CV_32FC1, 10.0, 1.5, -0.25);
  const Jet value = SampleBilinear(f, Jet(12.3, 0), Jet(7.6, 1));
  CHECK(value.a == Approx(10.0 + 1.5 * 12.3 - 0.25 * 7.6).margin(1e-4));
  CHECK(value.v[0] == Approx(1.5));
  CHECK(value.v[1] == Approx(-0.25));
}

TEST_CASE("Outside the image the nearest border value is taken, with zero derivative", "[core][sampling]") {
  using Jet = ceres::Jet<double, 2>;
  const cv::Mat f = LinearImage(CV_32FC1, 10.0, 1.5, -0.25);
  CHECK(SampleBilinear(f, -5.0, 3.0) == Approx(SampleBilinear(f, 0.0, 3.0)));
  CHECK(SampleBilinear(f, 100.0, 100.0) == Approx(10.0 + 1.5 * 39 - 0.25 * 29));
  CHECK(SampleBilinear(f, 2.0, -1e9) == Approx(13.0));
  const Jet outside = SampleBilinear(f, Jet(-3.0, 0), Jet(4.0, 1));
  CHECK(outside.v[0] == 0.0);
  CHECK(outside.v[1] == Approx(-0.25));
  CHECK(facetrack::InsideImage(39.0, 29.0, 40, 30));
  CHECK_FALSE(facetrack::InsideImage(39.01, 0.0, 40, 30));
  // A NaN position is clamped, never read out of bounds.
  CHECK(std::isfinite(SampleBilinear(f, std::nan(""), 2.0)));
  // A one-pixel image.
  const cv::Mat one(1, 1, CV_32FC1, cv::Scalar(7.0));
  CHECK(SampleBilinear(one, 0.3, -2.0) == Approx(7.0));
}

TEST_CASE("Bilinear sampling of a float image matches its formula to the bit, derivatives too", "[core][sampling]") {
  // A non-linear image, so that the interpolation's rounding shows, against
  // the interpolation written out; inside, and on the last row and column,
  // where the quick path of the common case leaves off.
  using Jet = ceres::Jet<double, 2>;
  cv::Mat f(30, 40, CV_32FC1);
  cv::randu(f, 0.0, 255.0);
  cv::RNG rng(7);
  for (int k = 0; k < 2000; ++k) {
    const double u = k % 10 == 0 ? 39.0 : rng.uniform(0.0, 39.0);
    const double v = k % 10 == 1 ? 29.0 : rng.uniform(0.0, 29.0);
    const int x0 = std::min(static_cast<int>(u), 38), y0 = std::min(static_cast<int>(v), 28);
    const double p00 = f.at<float>(y0, x0), p01 = f.at<float>(y0, x0 + 1);
    const double p10 = f.at<float>(y0 + 1, x0), p11 = f.at<float>(y0 + 1, x0 + 1);
    const double fx = u - x0, fy = v - y0;
    const double top = p00 + fx * (p01 - p00), bottom = p10 + fx * (p11 - p10);
    INFO("at (" << u << ", " << v << ")");
    REQUIRE(SampleBilinear(f, u, v) == top + fy * (bottom - top));
    const Jet j = SampleBilinear(f, Jet(u, 0), Jet(v, 1));
    REQUIRE(j.a == top + fy * (bottom - top));
    REQUIRE(j.v[0] == Approx((1.0 - fy) * (p01 - p00) + fy * (p11 - p10)));
    REQUIRE(j.v[1] == Approx(bottom - top));
  }
}
