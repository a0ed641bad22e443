#pragma once

#include <ceres/ceres.h>
#include <ceres/tiny_solver.h>
#include <ceres/tiny_solver_autodiff_function.h>
#include <Eigen/Core>

#include <chrono>
#include <cmath>
#include <string>

#include <facetrack/solvers/solve_options.h>

namespace facetrack {

// The Ceres settings of every stage: dense-QR Levenberg-Marquardt on one
// thread, silent, with the limits of `options`.
ceres::Solver::Options CeresSolverOptions(const SolveOptions& options);

// Solves `problem` with CeresSolverOptions(options).
SolveSummary Solve(const SolveOptions& options, ceres::Problem* problem);
// The same with Ceres options of the caller's (CeresSolverOptions changed:
// another linear solver, an ordering).
SolveSummary Solve(const ceres::Solver::Options& ceres_options, ceres::Problem* problem);

// Solves a small problem of one parameter block with ceres::TinySolver, the
// same Levenberg-Marquardt with the limits of `options` but no Problem to
// build and no bounds (the caller clamps): 2.4 times faster than Solve() on
// the eyebrow's problem (docs/solver_benchmark.md). `functor` is a cost
// functor with a templated operator()(const T* x, T* residuals) (automatic
// derivatives) and int NumResiduals(). false in usable when the solution is
// not finite.
template <int kParameters, typename Functor>
SolveSummary SolveTiny(const SolveOptions& options, const Functor& functor, Eigen::Matrix<double, kParameters, 1>* x) {
  const auto t0 = std::chrono::steady_clock::now();
  using Function = ceres::TinySolverAutoDiffFunction<Functor, Eigen::Dynamic, kParameters>;
  const Function function(functor);
  ceres::TinySolver<Function> solver;
  solver.options.max_num_iterations = options.max_iterations;
  solver.options.function_tolerance = options.function_tolerance;
  solver.options.gradient_tolerance = options.gradient_tolerance;
  solver.options.parameter_tolerance = options.parameter_tolerance;
  const auto& tiny = solver.Solve(function, x);
  SolveSummary summary;
  summary.usable = x->allFinite() && std::isfinite(tiny.final_cost);
  summary.iterations = tiny.iterations;
  summary.initial_cost = tiny.initial_cost;
  summary.final_cost = tiny.final_cost;
  summary.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  summary.message = "TinySolver status " + std::to_string(static_cast<int>(tiny.status));
  return summary;
}

}  // namespace facetrack
