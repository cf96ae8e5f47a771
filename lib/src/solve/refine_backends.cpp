#include "solve/refine_backends.hpp"

#include <ceres/ceres.h>
#include <ceres/tiny_solver.h>

namespace innik::detail {
namespace {

// Iteration stops once ‖fk(θ) − pose‖ < tolerance / kMargin (see
// RefineOptions::tolerance).
constexpr double kMargin = 1000.0;
// The seed-pull stage only chooses where the polish starts; it needs no
// precision, and its residual (the pull) does not vanish, so Levenberg–
// Marquardt converges only linearly there. It stops once the cost changes by
// less than this fraction (of the initial cost for TinySolver, of the
// current cost for ceres::Solve).
constexpr double kPullFunctionTolerance = 1e-6;

// ---------------------------------------------------------------------------
// TinySolver backend.

// The functor TinySolver wants, column-major Jacobian. R residuals and N
// parameters are compile-time sizes where they are common (a planar pose,
// 3–7 joints): TinySolver then keeps everything on the stack, allocates
// nothing and runs several times faster than with dynamic sizes.
template <int R, int N>
class TinyFunction {
 public:
  using Scalar = double;
  enum { NUM_RESIDUALS = R, NUM_PARAMETERS = N };

  explicit TinyFunction(const Residuals& residuals)
      : residuals_(residuals),
        J_row_major_(residuals.num_residuals(), residuals.num_parameters()) {}

  int NumResiduals() const { return residuals_.num_residuals(); }
  int NumParameters() const { return residuals_.num_parameters(); }

  bool operator()(const double* theta, double* r, double* J_col_major) const {
    if (!J_col_major) {
      residuals_.evaluate(theta, r, nullptr);
    } else {
      // Robot::evaluate writes row-major; TinySolver reads column-major.
      residuals_.evaluate(theta, r, J_row_major_.data());
      Eigen::Map<Eigen::Matrix<double, R, N>>(J_col_major, NumResiduals(), NumParameters()) =
          J_row_major_;
    }
    for (int i = 0; i < NumResiduals(); ++i) {
      if (!std::isfinite(r[i])) return false;
    }
    return true;
  }

 private:
  const Residuals& residuals_;
  mutable Eigen::Matrix<double, R, N, (N == 1 ? Eigen::ColMajor : Eigen::RowMajor)> J_row_major_;
};

template <int R, int N>
RefineTermination tiny_termination(int status) {
  using Solver = ceres::TinySolver<TinyFunction<R, N>>;
  switch (status) {
    case Solver::GRADIENT_TOO_SMALL:
      return RefineTermination::kGradientTolerance;
    case Solver::RELATIVE_STEP_SIZE_TOO_SMALL:
      return RefineTermination::kParameterTolerance;
    case Solver::COST_TOO_SMALL:
      return RefineTermination::kReachedTolerance;
    case Solver::HIT_MAX_ITERATIONS:
      return RefineTermination::kMaxIterations;
    case Solver::COST_CHANGE_TOO_SMALL:
      return RefineTermination::kFunctionTolerance;
  }
  return RefineTermination::kFailure;
}

// One Levenberg–Marquardt run in place on theta; returns iterations taken.
// termination gets why it stopped.
template <int R, int N>
int run_tiny_sized(const Residuals& residuals, bool stop_at_margin, const RefineOptions& options,
                   double* theta, RefineTermination* termination) {
  using Solver = ceres::TinySolver<TinyFunction<R, N>>;
  TinyFunction<R, N> function(residuals);
  Solver solver;
  // TinySolver's cost-change test is absolute in ‖r‖², ceres::Solve's
  // relative: scaled by the ‖r‖² at the start of each run below.
  const double relative_tolerance =
      stop_at_margin ? options.function_tolerance : kPullFunctionTolerance;
  Eigen::Matrix<double, R, 1> r(residuals.num_residuals());
  residuals.evaluate(theta, r.data(), nullptr);
  double scale = r.squaredNorm();
  solver.options.gradient_tolerance = options.gradient_tolerance;
  solver.options.parameter_tolerance = options.parameter_tolerance;
  // cost = ½‖r‖²; with the pull on, r holds more than the pose error, so
  // the threshold would not mean "reached the target": off then.
  const double margin = options.tolerance / kMargin;
  solver.options.cost_threshold = stop_at_margin ? 0.5 * margin * margin : 0.0;
  Eigen::Map<Eigen::Matrix<double, N, 1>> theta_map(theta, residuals.num_parameters());
  Eigen::Matrix<double, N, 1> x = theta_map;
  int iterations = 0;
  typename Solver::Status status;
  for (;;) {
    // TinySolver's loop runs iterations 1 .. max_num_iterations − 1.
    solver.options.max_num_iterations = options.max_iterations - iterations + 1;
    solver.options.function_tolerance = relative_tolerance * scale;
    const auto& summary = solver.Solve(function, &x);
    iterations += summary.iterations;
    status = summary.status;
    // Where convergence is linear (a stretched arm at exactly full reach)
    // the cost-change test fired at error 6.6e-9, above the target: the
    // polish goes on from there with the test rescaled (and LM's damping
    // reset) while that halves the cost at least, as ceres::Solve's
    // relative rule would.
    const double reached = 2 * summary.final_cost;
    if (!stop_at_margin || status != Solver::COST_CHANGE_TOO_SMALL ||
        iterations >= options.max_iterations || !(reached < 0.5 * scale)) {
      break;
    }
    scale = reached;
  }
  // Steps to non-finite residuals are rejected (their gain ratio is NaN), so
  // x is the best point seen; the check is a guard only.
  if (x.allFinite()) theta_map = x;
  *termination = tiny_termination<R, N>(status);
  return std::min(iterations, options.max_iterations);
}

// A planar pose (M = 2) and N joints: the polish stage has M residuals, the
// pull stage M + N.
template <int M, int N>
int run_tiny_fixed(const Residuals& residuals, bool stop_at_margin, const RefineOptions& options,
                   double* theta, RefineTermination* termination) {
  return residuals.num_residuals() == M
             ? run_tiny_sized<M, N>(residuals, stop_at_margin, options, theta, termination)
             : run_tiny_sized<M + N, N>(residuals, stop_at_margin, options, theta, termination);
}

}  // namespace

int run_tiny(const Residuals& residuals, bool stop_at_margin, const RefineOptions& options,
             double* theta, RefineTermination* termination) {
  if (residuals.pose_dim() == 2) {
    switch (residuals.num_parameters()) {
      case 3:
        return run_tiny_fixed<2, 3>(residuals, stop_at_margin, options, theta, termination);
      case 4:
        return run_tiny_fixed<2, 4>(residuals, stop_at_margin, options, theta, termination);
      case 5:
        return run_tiny_fixed<2, 5>(residuals, stop_at_margin, options, theta, termination);
      case 6:
        return run_tiny_fixed<2, 6>(residuals, stop_at_margin, options, theta, termination);
      case 7:
        return run_tiny_fixed<2, 7>(residuals, stop_at_margin, options, theta, termination);
      default:
        break;
    }
  }
  return run_tiny_sized<Eigen::Dynamic, Eigen::Dynamic>(residuals, stop_at_margin, options, theta,
                                                        termination);
}

namespace {

// ---------------------------------------------------------------------------
// ceres::Solve backend.

class CeresCost final : public ceres::CostFunction {
 public:
  explicit CeresCost(const Residuals& residuals) : residuals_(residuals) {
    set_num_residuals(residuals.num_residuals());
    mutable_parameter_block_sizes()->push_back(residuals.num_parameters());
  }

  bool Evaluate(double const* const* parameters, double* r, double** jacobians) const override {
    // Ceres's Jacobians are row-major, like Robot::evaluate's.
    double* J = jacobians ? jacobians[0] : nullptr;
    residuals_.evaluate(parameters[0], r, J);
    for (int i = 0; i < num_residuals(); ++i) {
      if (!std::isfinite(r[i])) return false;
    }
    return true;
  }

 private:
  const Residuals& residuals_;
};

// Ends the run once the pose error is below tolerance / kMargin, as
// TinySolver's cost_threshold does, so the backends stop alike.
class StopAtMargin final : public ceres::IterationCallback {
 public:
  explicit StopAtMargin(double cost_threshold) : threshold_(cost_threshold) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    return summary.cost < threshold_ ? ceres::SOLVER_TERMINATE_SUCCESSFULLY
                                     : ceres::SOLVER_CONTINUE;
  }

 private:
  double threshold_;
};

RefineTermination ceres_termination(const ceres::Solver::Summary& summary) {
  if (summary.termination_type == ceres::USER_SUCCESS) return RefineTermination::kReachedTolerance;
  if (summary.termination_type == ceres::NO_CONVERGENCE) return RefineTermination::kMaxIterations;
  if (summary.termination_type != ceres::CONVERGENCE) return RefineTermination::kFailure;
  // Ceres names the tolerance that ended a converged run only in its message.
  const std::string& why = summary.message;
  if (why.find("Function tolerance") != std::string::npos) {
    return RefineTermination::kFunctionTolerance;
  }
  if (why.find("Gradient tolerance") != std::string::npos) {
    return RefineTermination::kGradientTolerance;
  }
  return RefineTermination::kParameterTolerance;
}

}  // namespace

int run_ceres(const Residuals& residuals, const JointPrior* bounds, bool stop_at_margin,
              const RefineOptions& options, double* theta, RefineTermination* termination) {
  const int n = residuals.num_parameters();
  CeresCost cost(residuals);
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  problem.AddResidualBlock(&cost, nullptr, theta);
  if (bounds) {
    for (int j = 0; j < n; ++j) {
      if (std::isfinite(bounds->lower()[j])) {
        problem.SetParameterLowerBound(theta, j, bounds->lower()[j]);
      }
      if (std::isfinite(bounds->upper()[j])) {
        problem.SetParameterUpperBound(theta, j, bounds->upper()[j]);
      }
    }
  }
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance =
      stop_at_margin ? options.function_tolerance : kPullFunctionTolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.num_threads = 1;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.logging_type = ceres::SILENT;
  const double margin = options.tolerance / kMargin;
  StopAtMargin stop(0.5 * margin * margin);
  if (stop_at_margin) solver_options.callbacks.push_back(&stop);
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  *termination = ceres_termination(summary);
  // iterations[0] is the evaluation at the seed, not a step.
  return std::max(0, static_cast<int>(summary.iterations.size()) - 1);
}

// ---------------------------------------------------------------------------

// The bounded Levenberg–Marquardt of bounded_lm.cpp, with the stopping
// rules of RefineOptions.
int run_bounded(const Residuals& residuals, const JointPrior* bounds, bool stop_at_margin,
                const RefineOptions& options, double* theta, RefineTermination* termination) {
  BoundedLmOptions lm;
  lm.max_iterations = options.max_iterations;
  const double margin = options.tolerance / kMargin;
  lm.cost_threshold = stop_at_margin ? 0.5 * margin * margin : 0.0;
  lm.function_tolerance = stop_at_margin ? options.function_tolerance : kPullFunctionTolerance;
  lm.gradient_tolerance = options.gradient_tolerance;
  lm.parameter_tolerance = options.parameter_tolerance;
  const BoundedLmResult result = bounded_lm(residuals, bounds ? bounds->lower().data() : nullptr,
                                            bounds ? bounds->upper().data() : nullptr, lm, theta);
  *termination = result.termination;
  return result.iterations;
}

}  // namespace innik::detail
