#pragma once

#include <string>

namespace facetrack {

// The solver settings every fitting stage shares (one type in every stage).
struct SolveOptions {
  int max_iterations = 10;               // Levenberg-Marquardt iterations (thesis table 1: 10). > 0.
  double function_tolerance = 1e-6;      // Relative cost change that stops the solve. >= 0.
  double gradient_tolerance = 1e-10;     // Max-norm of the gradient that stops the solve (thesis 3.3 eps1). >= 0.
  double parameter_tolerance = 1e-8;     // Relative step size that stops the solve (thesis 3.3 eps2). >= 0.
  bool Check(std::string* error) const;  // false and a message when out of range; never aborts.
};

// What a solve did, for the per-frame results and the solver benchmark.
struct SolveSummary {
  bool usable = false;        // Ceres returned a usable solution (converged or ran out of iterations).
  int iterations = 0;         // Levenberg-Marquardt iterations taken.
  double initial_cost = 0.0;  // Ceres cost, 0.5 * sum of squared residuals, at the start.
  double final_cost = 0.0;    // The same at the end.
  double time_ms = 0.0;       // Wall time inside Ceres.
  std::string message;        // Ceres' termination message.
};

}  // namespace facetrack
