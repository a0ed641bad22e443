#pragma once

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include <facetrack/core/scalar.h>

namespace facetrack {

// True when (u, v) lies inside the pixel centres of a width x height image, so
// that bilinear sampling there uses no border value. Pixel (0, 0)'s centre is
// (0, 0), as in docs/conventions.md.
inline bool InsideImage(double u, double v, int width, int height) {
  return u >= 0.0 && v >= 0.0 && u <= width - 1.0 && v <= height - 1.0;
}

// Bilinear interpolation of a one-channel image (CV_8UC1 or CV_32FC1, CHECKed)
// at the real position (u, v), templated on the scalar so that automatic
// differentiation flows through the position (the derivative is the image
// gradient of the interpolating surface).
//
// Border: a position outside the pixel centres is first clamped to the
// nearest position inside them, so it takes the value of the nearest border
// point and has zero derivative there (edge replication). Callers that must
// not use such values test InsideImage() first.
template <typename T>
T SampleBilinear(const cv::Mat& image, const T& u, const T& v) {
  // The common case (a float image, a position strictly inside the pixel
  // centres) without the checks and clamps below: the same arithmetic, so
  // the same value and derivatives to the bit, in a fraction of the time
  // (docs/performance.md).
  if (image.type() == CV_32FC1) {
    const double uq = ScalarValue(u);
    const double vq = ScalarValue(v);
    if (uq >= 0.0 && vq >= 0.0 && uq < image.cols - 1.0 && vq < image.rows - 1.0) {
      const int x0 = static_cast<int>(uq);
      const int y0 = static_cast<int>(vq);
      const float* row0 = image.ptr<float>(y0) + x0;
      const float* row1 = image.ptr<float>(y0 + 1) + x0;
      const double p00 = row0[0], p01 = row0[1], p10 = row1[0], p11 = row1[1];
      const T fx = u - T(x0);
      const T fy = v - T(y0);
      const T top = T(p00) + fx * T(p01 - p00);
      const T bottom = T(p10) + fx * T(p11 - p10);
      return top + fy * (bottom - top);
    }
  }
  // Programmer errors (glog's LOG(FATAL); no CHECK macro in headers that tests include).
  if (image.empty() || (image.type() != CV_8UC1 && image.type() != CV_32FC1)) {
    LOG(FATAL) << "SampleBilinear needs a non-empty CV_8UC1 or CV_32FC1 image";
  }
  const int width = image.cols;
  const int height = image.rows;
  const double uf = ScalarValue(u);
  const double vf = ScalarValue(v);
  // Clamp; a clamped coordinate is a constant (no derivative).
  const bool u_clamped = !(uf >= 0.0 && uf <= width - 1.0);
  const bool v_clamped = !(vf >= 0.0 && vf <= height - 1.0);
  const double uc = u_clamped ? std::clamp(std::isnan(uf) ? 0.0 : uf, 0.0, width - 1.0) : uf;
  const double vc = v_clamped ? std::clamp(std::isnan(vf) ? 0.0 : vf, 0.0, height - 1.0) : vf;
  int x0 = static_cast<int>(std::floor(uc));
  int y0 = static_cast<int>(std::floor(vc));
  x0 = std::min(x0, std::max(width - 2, 0));
  y0 = std::min(y0, std::max(height - 2, 0));
  const int x1 = std::min(x0 + 1, width - 1);
  const int y1 = std::min(y0 + 1, height - 1);
  const T fx = u_clamped ? T(uc - x0) : u - T(x0);
  const T fy = v_clamped ? T(vc - y0) : v - T(y0);
  double p00, p01, p10, p11;  // p<row><col>
  if (image.type() == CV_8UC1) {
    p00 = image.at<uint8_t>(y0, x0);
    p01 = image.at<uint8_t>(y0, x1);
    p10 = image.at<uint8_t>(y1, x0);
    p11 = image.at<uint8_t>(y1, x1);
  } else {
    p00 = image.at<float>(y0, x0);
    p01 = image.at<float>(y0, x1);
    p10 = image.at<float>(y1, x0);
    p11 = image.at<float>(y1, x1);
  }
  const T top = T(p00) + fx * T(p01 - p00);
  const T bottom = T(p10) + fx * T(p11 - p10);
  return top + fy * (bottom - top);
}

}  // namespace facetrack
