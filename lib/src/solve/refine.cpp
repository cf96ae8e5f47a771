#include "innik/solve/refine.hpp"

#include "solve/refine_unchecked.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "solve/refine_backends.hpp"

namespace innik {
namespace {

using detail::Residuals;
using detail::run_bounded;
using detail::run_ceres;
using detail::run_tiny;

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

}  // namespace innik
