#pragma once

namespace facetrack {

// The value part of a scalar that may be an automatic-differentiation type.
// Templated math in core/ works on double and on ceres::Jet without including
// Ceres: a Jet keeps its value in the member `a`.
template <typename T>
inline double ScalarValue(const T& x) {
  return x.a;
}
inline double ScalarValue(double x) { return x; }
inline double ScalarValue(float x) { return static_cast<double>(x); }

}  // namespace facetrack
