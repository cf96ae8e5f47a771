#include "innik/solve/refine.hpp"

#include "solve/refine_unchecked.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/tiny_solver.h>

#include "solve/bounded_lm.hpp"

namespace innik {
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

// Residuals of the refinement problem at theta (n values):
//   r[0..m)    = e(θ; pose), the robot's pose error (fk(θ) − pose for a
//                planar arm; m = error_dim)
//   r[m..m+n)  = w (θ − seed)          only when w > 0 (the seed pull)
// and their Jacobian, row-major (m [+ n]) × n. Shared by both backends so
// that they minimise exactly the same function.
class Residuals final : public LeastSquares {
 public:
  Residuals(const Robot& robot, const double* pose, const double* anchor, double pull)
      : robot_(robot),
        pose_(pose),
        anchor_(anchor),
        pull_(pull),
        m_(robot.error_dim()),
        n_(robot.dof()) {}

  int num_residuals() const override { return m_ + (pull_ > 0 ? n_ : 0); }
  int pose_dim() const { return m_; }
  int num_parameters() const override { return n_; }

  void evaluate(const double* theta, double* r, double* J_row_major) const override {
    // pose_error() writes the m × n error Jacobian as the first m rows.
    robot_.pose_error(theta, pose_, r, J_row_major);
    if (pull_ > 0) {
      for (int j = 0; j < n_; ++j) r[m_ + j] = pull_ * (theta[j] - anchor_[j]);
      if (J_row_major) {
        double* J_pull = J_row_major + m_ * n_;
        std::fill(J_pull, J_pull + n_ * n_, 0.0);
        for (int j = 0; j < n_; ++j) J_pull[j * n_ + j] = pull_;
      }
    }
  }

 private:
  const Robot& robot_;
  const double* pose_;
  const double* anchor_;
  double pull_;
  int m_, n_;
};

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

double pose_error(const Robot& robot, const double* theta, const double* pose, double* scratch) {
  robot.pose_error(theta, pose, scratch, nullptr);
  double sum = 0.0;
  for (int i = 0; i < robot.error_dim(); ++i) sum += scratch[i] * scratch[i];
  return std::sqrt(sum);
}

void check_finite(const double* values, int size, const char* arg) {
  for (int i = 0; i < size; ++i) {
    if (!std::isfinite(values[i])) {
      std::ostringstream msg;
      msg << arg << ": value " << i << " is not finite (" << values[i] << ")";
      throw std::invalid_argument(msg.str());
    }
  }
}

}  // namespace

bool RefineOptions::is_valid(std::string* why) const {
  std::ostringstream msg;
  auto nonneg = [](double v) { return v >= 0 && std::isfinite(v); };
  if (backend != RefineBackend::kTinySolver && backend != RefineBackend::kCeresSolve &&
      backend != RefineBackend::kBoundedLM) {
    msg << "backend: unknown value " << static_cast<int>(backend);
  } else if (max_iterations < 0) {
    msg << "max_iterations: must be >= 0, got " << max_iterations;
  } else if (!(tolerance > 0) || !std::isfinite(tolerance)) {
    msg << "tolerance: must be finite and > 0, got " << tolerance;
  } else if (!nonneg(function_tolerance)) {
    msg << "function_tolerance: must be finite and >= 0, got " << function_tolerance;
  } else if (!nonneg(gradient_tolerance)) {
    msg << "gradient_tolerance: must be finite and >= 0, got " << gradient_tolerance;
  } else if (!nonneg(parameter_tolerance)) {
    msg << "parameter_tolerance: must be finite and >= 0, got " << parameter_tolerance;
  } else if (!nonneg(seed_pull)) {
    msg << "seed_pull: must be finite and >= 0, got " << seed_pull;
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

std::string RefineSummary::brief_report() const {
  std::ostringstream out;
  out << (converged ? "converged" : "not converged") << " (" << refine_backend_name(backend) << ", "
      << iterations << " iterations): error " << initial_error << " -> " << final_error
      << (within_limits ? "" : ", outside limits") << "; ";
  if (pull_termination != RefineTermination::kNotRun) {
    out << "pull: " << refine_termination_name(pull_termination) << ", polish: ";
  }
  out << refine_termination_name(termination);
  return out.str();
}

bool is_converged(double error, bool within_limits, const RefineOptions& options) {
  return error <= options.tolerance && (within_limits || !options.use_limits);
}

RefineSummary refine(const Robot& robot, const JointPrior* limits, const double* pose,
                     const double* seed, double* out, const RefineOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  if (!pose) throw std::invalid_argument("pose: null pointer");
  if (!seed) throw std::invalid_argument("seed: null pointer");
  if (!out) throw std::invalid_argument("out: null pointer");
  const int n = robot.dof(), m = robot.pose_dim();
  if (limits && limits->dof() != n) {
    throw std::invalid_argument("limits: expected " + std::to_string(n) +
                                " joints (the robot's), got " + std::to_string(limits->dof()));
  }
  check_finite(pose, m, "pose");
  check_finite(seed, n, "seed");
  return detail::refine_unchecked(robot, limits, pose, seed, out, options);
}

namespace detail {

double pose_error_norm(const Robot& robot, const double* theta, const double* pose) {
  constexpr int kStack = 64;
  double stack[kStack];
  std::vector<double> heap;
  double* scratch = stack;
  if (robot.error_dim() > kStack) {
    heap.resize(static_cast<std::size_t>(robot.error_dim()));
    scratch = heap.data();
  }
  return pose_error(robot, theta, pose, scratch);
}

RefineSummary refine_unchecked(const Robot& robot, const JointPrior* limits, const double* pose,
                               const double* seed, double* out, const RefineOptions& options) {
  const int n = robot.dof(), me = robot.error_dim();
  const bool bounded = limits && options.use_limits && limits->has_limits();
  RefineSummary summary;
  // TinySolver cannot take the bounds: ceres::Solve does, unless the
  // bounded LM of bounded_lm.cpp was asked for.
  summary.backend = bounded && options.backend == RefineBackend::kTinySolver
                        ? RefineBackend::kCeresSolve
                        : options.backend;

  // The seed is kept: out may alias it, and the pull is towards it. On the
  // stack for the usual sizes: the solver's hot path allocates nothing.
  constexpr int kStack = 64;
  double anchor_stack[kStack], scratch_stack[kStack];
  std::vector<double> anchor_heap, scratch_heap;
  double* anchor = anchor_stack;
  double* scratch = scratch_stack;
  if (n > kStack || me > kStack) {
    anchor_heap.resize(static_cast<std::size_t>(n));
    scratch_heap.resize(static_cast<std::size_t>(me));
    anchor = anchor_heap.data();
    scratch = scratch_heap.data();
  }
  std::copy(seed, seed + n, anchor);
  std::copy(anchor, anchor + n, out);
  summary.initial_error = pose_error(robot, seed, pose, scratch);
  summary.iterations = 0;
  if (!std::isfinite(summary.initial_error)) {
    // A non-finite seed (a diverged network) cannot be refined: a failure
    // of this solution, reported, never a silent NaN "solution".
    summary.final_error = summary.initial_error;
    summary.within_limits = !limits || limits->within_limits(out);
    summary.termination = RefineTermination::kFailure;
    return summary;
  }
  if (bounded) {
    // ceres::Solve needs a feasible start.
    for (int j = 0; j < n; ++j) {
      out[j] = std::clamp(out[j], limits->lower()[j], limits->upper()[j]);
    }
  }

  auto run = [&](const Residuals& residuals, bool stop_at_margin, RefineTermination* termination) {
    switch (summary.backend) {
      case RefineBackend::kTinySolver:
        return run_tiny(residuals, stop_at_margin, options, out, termination);
      case RefineBackend::kBoundedLM:
        return run_bounded(residuals, bounded ? limits : nullptr, stop_at_margin, options, out,
                           termination);
      default:
        return run_ceres(residuals, bounded ? limits : nullptr, stop_at_margin, options, out,
                         termination);
    }
  };
  if (options.seed_pull > 0) {
    // Stage 1: where on the solution set to land (near the seed).
    summary.iterations +=
        run(Residuals(robot, pose, anchor, options.seed_pull), false, &summary.pull_termination);
  }
  // Stage 2 (the only one without a pull): reach the target.
  summary.iterations += run(Residuals(robot, pose, anchor, 0.0), true, &summary.termination);

  summary.final_error = pose_error(robot, out, pose, scratch);
  summary.within_limits = !limits || limits->within_limits(out);
  summary.converged = is_converged(summary.final_error, summary.within_limits, options);
  return summary;
}

}  // namespace detail

const char* refine_backend_name(RefineBackend backend) {
  switch (backend) {
    case RefineBackend::kTinySolver:
      return "tiny";
    case RefineBackend::kCeresSolve:
      return "ceres";
    case RefineBackend::kBoundedLM:
      return "bounded";
  }
  return "unknown";
}

RefineBackend refine_backend_from_name(const std::string& name) {
  if (name == "tiny") return RefineBackend::kTinySolver;
  if (name == "ceres") return RefineBackend::kCeresSolve;
  if (name == "bounded") return RefineBackend::kBoundedLM;
  throw std::invalid_argument("backend: unknown name '" + name +
                              "' (expected tiny, ceres or bounded)");
}

const char* refine_termination_name(RefineTermination termination) {
  switch (termination) {
    case RefineTermination::kNotRun:
      return "not-run";
    case RefineTermination::kReachedTolerance:
      return "reached-tolerance";
    case RefineTermination::kFunctionTolerance:
      return "function-tolerance";
    case RefineTermination::kGradientTolerance:
      return "gradient-tolerance";
    case RefineTermination::kParameterTolerance:
      return "parameter-tolerance";
    case RefineTermination::kMaxIterations:
      return "max-iterations";
    case RefineTermination::kFailure:
      return "failure";
  }
  return "unknown";
}

}  // namespace innik
