#include "innik/solve/restarts.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "innik/core/random.hpp"
#include "innik/core/random_streams.hpp"

namespace innik {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kPi = 3.14159265358979323846;

// Unbounded joints are drawn from one turn around 0.
double range_lower(double lower) { return std::isfinite(lower) ? lower : -kPi; }
double range_upper(double upper) { return std::isfinite(upper) ? upper : kPi; }

bool is_distinct(const std::vector<Solution>& found, const Eigen::VectorXd& theta, double tol) {
  for (const Solution& s : found) {
    if ((s.joints - theta).cwiseAbs().maxCoeff() <= tol) return false;
  }
  return true;
}

}  // namespace

bool RestartOptions::is_valid(std::string* why) const {
  std::ostringstream msg;
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (k < 1) {
    msg << "k: must be >= 1, got " << k;
  } else if (!positive(time_cap)) {
    msg << "time_cap: must be finite and > 0, got " << time_cap;
  } else if (max_starts < 1) {
    msg << "max_starts: must be >= 1, got " << max_starts;
  } else if (!positive(tolerance)) {
    msg << "tolerance: must be finite and > 0, got " << tolerance;
  } else if (!positive(distinct)) {
    msg << "distinct: must be finite and > 0, got " << distinct;
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

Eigen::VectorXd mid_limits(const Robot& robot) {
  const Eigen::VectorXd lo = robot.lower_limits(), hi = robot.upper_limits();
  Eigen::VectorXd mid(robot.dof());
  for (int j = 0; j < robot.dof(); ++j) {
    mid[j] = std::isfinite(lo[j]) && std::isfinite(hi[j]) ? 0.5 * (lo[j] + hi[j]) : 0.0;
  }
  return mid;
}

bool within_robot_limits(const Robot& robot, const double* theta) {
  const Eigen::VectorXd lo = robot.lower_limits(), hi = robot.upper_limits();
  for (int j = 0; j < robot.dof(); ++j) {
    if (!(theta[j] >= lo[j] && theta[j] <= hi[j])) return false;
  }
  return true;
}

Solutions solve_with_restarts(const LocalIk& local, const Eigen::VectorXd& target,
                              const RestartOptions& options) {
  const auto t0 = Clock::now();
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  const Robot& robot = local.robot();
  if (target.size() != robot.pose_dim()) {
    std::ostringstream msg;
    msg << "target: expected " << robot.pose_dim() << " values, got " << target.size();
    throw std::invalid_argument(msg.str());
  }
  if (!target.allFinite()) throw std::invalid_argument("target: values must be finite");

  const int n = robot.dof();
  const Eigen::VectorXd lo = robot.lower_limits(), hi = robot.upper_limits();
  // Per-target stream: the same seed and target give the same starts.
  Rng rng(stream_seed(options.seed, StreamDomain::kRestartStarts,
                      pose_hash(target.data(), static_cast<int>(target.size()))));
  Solutions out;
  out.pose = target;
  Solution best;
  Eigen::VectorXd start(n), theta(n);
  const std::vector<Eigen::VectorXd> preferred = local.preferred_starts(target.data(), options.k);
  const int num_preferred = static_cast<int>(preferred.size());
  for (int s = 0; s < options.max_starts; ++s) {
    if (s < num_preferred) {
      start = preferred[static_cast<std::size_t>(s)];
    } else if (s == 0 && options.first_from_mid) {
      start = mid_limits(robot);
    } else {
      for (int j = 0; j < n; ++j) {
        const double a = range_lower(lo[j]), b = range_upper(hi[j]);
        start[j] = a + (b - a) * rng.uniform();
      }
    }
    const auto ts = Clock::now();
    const LocalRun run = local.run(target.data(), start.data(), theta.data());
    const auto te = Clock::now();
    const bool ok = run.error <= options.tolerance && within_robot_limits(robot, theta.data());
    if (ok && is_distinct(out.solutions, theta, options.distinct)) {
      Solution sol;
      sol.seed = start;
      sol.seed_error = run.start_error;
      sol.joints = theta;
      sol.error = run.error;
      sol.converged = true;
      sol.iterations = run.iterations;
      sol.termination = run.termination;
      sol.seconds = std::chrono::duration<double>(te - ts).count();
      out.solutions.push_back(std::move(sol));
      if (out.size() >= options.k) break;
    } else if (!ok && (best.error < 0 || run.error < best.error)) {
      best.seed = start;
      best.seed_error = run.start_error;
      best.joints = theta;
      best.error = run.error;
      best.iterations = run.iterations;
      best.termination = run.termination;
      best.seconds = std::chrono::duration<double>(te - ts).count();
    }
    if (std::chrono::duration<double>(te - t0).count() >= options.time_cap) break;
  }
  if (out.solutions.empty() && best.error >= 0) out.solutions.push_back(std::move(best));
  out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

}  // namespace innik
