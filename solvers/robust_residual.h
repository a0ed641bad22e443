#pragma once

#include <cmath>

#include <facetrack/core/scalar.h>

namespace facetrack {

// Robust losses applied inside a cost functor, to each point's residual of
// a block that holds many points (Ceres applies a ceres::LossFunction to a
// whole block, and one block per point costs a third more per frame; see
// docs/robust_fitting.md). A point's residual r (one value, or the u, v
// pair of a projected point) is multiplied by a factor f(|r|^2) so that
// |f r|^2 = rho(|r|^2): a least-squares solver then minimises sum rho.
// scale > 0, in the residual's units: where the loss leaves least squares.
//
// Both factors are 1 at r = 0 with a finite derivative, so automatic
// differentiation is exact at a perfect fit.

// Cauchy: rho(s) = b^2 log(1 + s / b^2). Its influence falls off as 1 / r:
// a far point still pulls a little.
template <typename T>
T CauchyFactor(const T& squared_norm, double scale) {
  using std::log;
  using std::sqrt;
  const double b2 = scale * scale;
  const T u = squared_norm / b2;
  // log(1 + u) / u -> 1 - u / 2 near 0; the series keeps the derivative there.
  if (ScalarValue(u) < 1e-6) return T(1.0) - 0.25 * u;
  return sqrt(log(T(1.0) + u) / u);
}

// Geman-McClure: rho(s) = s / (1 + s / b^2). Redescending: a point far
// beyond the scale stops pulling at all (an occluder's texture in a
// template), but the solve must start near the answer.
template <typename T>
T GemanMcClureFactor(const T& squared_norm, double scale) {
  using std::sqrt;
  return T(1.0) / sqrt(T(1.0) + squared_norm / (scale * scale));
}

// A loss chosen by option: what a functor holds.
struct RobustLoss {
  enum class Kind { kNone, kCauchy, kGemanMcClure };
  Kind kind = Kind::kNone;  // kNone: least squares, the factor is 1.
  double scale = 1.0;       // > 0 unless kNone.

  template <typename T>
  T Factor(const T& squared_norm) const {
    switch (kind) {
      case Kind::kCauchy:
        return CauchyFactor(squared_norm, scale);
      case Kind::kGemanMcClure:
        return GemanMcClureFactor(squared_norm, scale);
      case Kind::kNone:
        break;
    }
    return T(1.0);
  }
  bool active() const { return kind != Kind::kNone; }
};

}  // namespace facetrack
