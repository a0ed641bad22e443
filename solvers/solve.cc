#include <facetrack/solvers/solve.h>

#include <glog/logging.h>

#include <facetrack/core/option_check.h>

namespace facetrack {

bool SolveOptions::Check(std::string* error) const {
  return OptionCheck("solver", error)
      .AtLeast("max_iterations", max_iterations, 1)
      .AtLeast("function_tolerance", function_tolerance, 0.0)
      .Below("function_tolerance", function_tolerance, 1.0)
      .AtLeast("gradient_tolerance", gradient_tolerance, 0.0)
      .AtLeast("parameter_tolerance", parameter_tolerance, 0.0)
      .ok();
}

ceres::Solver::Options CeresSolverOptions(const SolveOptions& options) {
  ceres::Solver::Options ceres_options;
  ceres_options.linear_solver_type = ceres::DENSE_QR;
  ceres_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  ceres_options.max_num_iterations = options.max_iterations;
  ceres_options.function_tolerance = options.function_tolerance;
  ceres_options.gradient_tolerance = options.gradient_tolerance;
  ceres_options.parameter_tolerance = options.parameter_tolerance;
  ceres_options.num_threads = 1;
  ceres_options.logging_type = ceres::SILENT;
  ceres_options.minimizer_progress_to_stdout = false;
  return ceres_options;
}

SolveSummary Solve(const SolveOptions& options, ceres::Problem* problem) {
  return Solve(CeresSolverOptions(options), problem);
}

SolveSummary Solve(const ceres::Solver::Options& ceres_options, ceres::Problem* problem) {
  CHECK(problem != nullptr);
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(ceres_options, problem, &ceres_summary);
  SolveSummary summary;
  summary.usable = ceres_summary.IsSolutionUsable();
  summary.iterations = static_cast<int>(ceres_summary.iterations.size()) - 1;  // iterations[0] is the start.
  summary.initial_cost = ceres_summary.initial_cost;
  summary.final_cost = ceres_summary.final_cost;
  summary.time_ms = ceres_summary.total_time_in_seconds * 1e3;
  summary.message = ceres_summary.message;
  return summary;
}

}  // namespace facetrack
