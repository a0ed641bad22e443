#pragma once

#include <string>
#include <vector>

#include <ceres/ceres.h>

namespace facetrack::test {

// Whether a cost function's Jacobians agree with numeric differentiation at
// `parameters` (one pointer per parameter block), to a relative 1e-6.
// ceres::GradientChecker differentiates with Ridders' method, by default from
// a first step of 1 % of each parameter: 3 px of translation, across pixel
// edges of a bilinear image and around the kinks of a summed distance. A
// small first step measures the derivative these functors actually have.
// The checker's report goes to *log.
inline bool JacobiansAgree(ceres::CostFunction* cost, const std::vector<const double*>& parameters,
                           std::string* log) {
  ceres::NumericDiffOptions numeric_diff;
  numeric_diff.ridders_relative_initial_step_size = 1e-6;
  ceres::GradientChecker checker(cost, static_cast<std::vector<const ceres::Manifold*>*>(nullptr), numeric_diff);
  ceres::GradientChecker::ProbeResults results;
  const bool agrees = checker.Probe(parameters.data(), 1e-6, &results);
  *log = results.error_log;
  return agrees;
}

}  // namespace facetrack::test
