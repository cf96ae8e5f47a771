#include "innik/solve/refine.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/tiny_solver.h>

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
//   r[0..m)    = fk(θ) − pose
//   r[m..m+n)  = w (θ − seed)          only when w > 0 (the seed pull)
// and their Jacobian, row-major (m [+ n]) × n. Shared by both backends so
// that they minimise exactly the same function.
class Residuals {
 public:
  Residuals(const Robot& robot, const double* pose, const double* anchor, double pull)
      : robot_(robot),
        pose_(pose),
        anchor_(anchor),
        pull_(pull),
        m_(robot.pose_dim()),
        n_(robot.dof()) {}

  int num_residuals() const { return m_ + (pull_ > 0 ? n_ : 0); }
  int pose_dim() const { return m_; }
  int num_parameters() const { return n_; }

  void evaluate(const double* theta, double* r, double* J_row_major) const {
    // evaluate() writes the m × n pose Jacobian as the first m rows.
    robot_.evaluate(theta, r, J_row_major);
    for (int i = 0; i < m_; ++i) r[i] -= pose_[i];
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
const char* tiny_status_name(int status) {
  using Solver = ceres::TinySolver<TinyFunction<R, N>>;
  switch (status) {
    case Solver::GRADIENT_TOO_SMALL:
      return "gradient tolerance reached";
    case Solver::RELATIVE_STEP_SIZE_TOO_SMALL:
      return "parameter tolerance reached";
    case Solver::COST_TOO_SMALL:
      return "error below tolerance/1000";
    case Solver::HIT_MAX_ITERATIONS:
      return "max_iterations reached";
    case Solver::COST_CHANGE_TOO_SMALL:
      return "function tolerance reached";
  }
  return "unknown";
}

// One Levenberg–Marquardt run in place on theta; returns iterations taken.
// termination, when not null, gets why it stopped.
template <int R, int N>
int run_tiny_sized(const Residuals& residuals, bool stop_at_margin, const RefineOptions& options,
                   double* theta, std::string* termination) {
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
  if (termination) *termination = tiny_status_name<R, N>(status);
  return std::min(iterations, options.max_iterations);
}

// A planar pose (M = 2) and N joints: the polish stage has M residuals, the
// pull stage M + N.
template <int M, int N>
int run_tiny_fixed(const Residuals& residuals, bool stop_at_margin, const RefineOptions& options,
                   double* theta, std::string* termination) {
  return residuals.num_residuals() == M
             ? run_tiny_sized<M, N>(residuals, stop_at_margin, options, theta, termination)
             : run_tiny_sized<M + N, N>(residuals, stop_at_margin, options, theta, termination);
}

int run_tiny(const Residuals& residuals, bool stop_at_margin, const RefineOptions& options,
             double* theta, std::string* termination) {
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

int run_ceres(const Residuals& residuals, const JointPrior* bounds, bool stop_at_margin,
              const RefineOptions& options, double* theta, std::string* termination) {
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
  if (!termination) {
  } else if (summary.termination_type == ceres::USER_SUCCESS) {
    *termination = "error below tolerance/1000";
  } else {
    *termination = std::string(ceres::TerminationTypeToString(summary.termination_type)) + ": " +
                   summary.message;
  }
  // iterations[0] is the evaluation at the seed, not a step.
  return std::max(0, static_cast<int>(summary.iterations.size()) - 1);
}

// ---------------------------------------------------------------------------

double pose_error(const Robot& robot, const double* theta, const double* pose, double* scratch) {
  robot.evaluate(theta, scratch, nullptr);
  double sum = 0.0;
  for (int i = 0; i < robot.pose_dim(); ++i) {
    const double d = scratch[i] - pose[i];
    sum += d * d;
  }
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
  if (backend != RefineBackend::kTinySolver && backend != RefineBackend::kCeresSolve) {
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
  out << (converged ? "converged" : "not converged") << " (" << backend << ", " << iterations
      << " iterations): error " << initial_error << " -> " << final_error
      << (within_limits ? "" : ", outside limits") << "; " << termination;
  return out.str();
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

  const bool bounded = limits && options.use_limits && limits->has_limits();
  const RefineBackend backend = bounded ? RefineBackend::kCeresSolve : options.backend;

  // The seed is kept: out may alias it, and the pull is towards it. On the
  // stack for the usual sizes: the solver's hot path allocates nothing.
  constexpr int kStack = 64;
  double anchor_stack[kStack], scratch_stack[kStack];
  std::vector<double> anchor_heap, scratch_heap;
  double* anchor = anchor_stack;
  double* scratch = scratch_stack;
  if (n > kStack || m > kStack) {
    anchor_heap.resize(static_cast<std::size_t>(n));
    scratch_heap.resize(static_cast<std::size_t>(m));
    anchor = anchor_heap.data();
    scratch = scratch_heap.data();
  }
  std::copy(seed, seed + n, anchor);
  RefineSummary summary;
  if (options.describe) summary.backend = refine_backend_name(backend);
  summary.initial_error = pose_error(robot, seed, pose, scratch);

  std::copy(anchor, anchor + n, out);
  if (bounded) {
    // ceres::Solve needs a feasible start.
    for (int j = 0; j < n; ++j) {
      out[j] = std::clamp(out[j], limits->lower()[j], limits->upper()[j]);
    }
  }

  auto run = [&](const Residuals& residuals, bool stop_at_margin, std::string* termination) {
    return backend == RefineBackend::kTinySolver
               ? run_tiny(residuals, stop_at_margin, options, out, termination)
               : run_ceres(residuals, bounded ? limits : nullptr, stop_at_margin, options, out,
                           termination);
  };

  summary.iterations = 0;
  std::string pulled, polished;
  if (options.seed_pull > 0) {
    // Stage 1: where on the solution set to land (near the seed).
    summary.iterations += run(Residuals(robot, pose, anchor, options.seed_pull), false,
                              options.describe ? &pulled : nullptr);
    if (options.describe) summary.termination = "pull: " + pulled + "; polish: ";
  }
  // Stage 2 (the only one without a pull): reach the target.
  summary.iterations +=
      run(Residuals(robot, pose, anchor, 0.0), true, options.describe ? &polished : nullptr);
  if (options.describe) summary.termination += polished;

  summary.final_error = pose_error(robot, out, pose, scratch);
  summary.within_limits = !limits || limits->within_limits(out);
  summary.converged =
      summary.final_error <= options.tolerance && (summary.within_limits || !options.use_limits);
  return summary;
}

const char* refine_backend_name(RefineBackend backend) {
  switch (backend) {
    case RefineBackend::kTinySolver:
      return "tiny";
    case RefineBackend::kCeresSolve:
      return "ceres";
  }
  return "unknown";
}

RefineBackend refine_backend_from_name(const std::string& name) {
  if (name == "tiny") return RefineBackend::kTinySolver;
  if (name == "ceres") return RefineBackend::kCeresSolve;
  throw std::invalid_argument("backend: unknown name '" + name + "' (expected tiny or ceres)");
}

}  // namespace innik
