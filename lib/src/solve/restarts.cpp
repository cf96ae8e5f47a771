#include "innik/solve/restarts.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "innik/core/random.hpp"
#include "innik/core/random_streams.hpp"
#include "innik/robot/ik_error.hpp"
#include "innik/robot/prior.hpp"
#include "solve/checks.hpp"

namespace innik {
namespace {

using Clock = std::chrono::steady_clock;

bool is_distinct(const std::vector<Solution>& found, const Eigen::VectorXd& theta, double tol) {
  for (const Solution& s : found) {
    if ((s.joints - theta).cwiseAbs().maxCoeff() <= tol) return false;
  }
  return true;
}

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

bool RestartOptions::is_valid(std::string* why) const {
  std::ostringstream msg;
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (k < 1 || k > kMaxSolutions) {
    msg << "k: must be in [1, " << kMaxSolutions << "], got " << k;
  } else if (!(time_cap >= 0 && time_cap <= kMaxTimeCap)) {
    msg << "time_cap: must be in [0, " << kMaxTimeCap << "] s, got " << time_cap;
  } else if (first_start_runs < 1) {
    msg << "first_start_runs: must be >= 1, got " << first_start_runs;
  } else if (max_starts < 1) {
    msg << "max_starts: must be >= 1, got " << max_starts;
  } else if (time_cap == 0 && max_starts >= kUnlimitedStarts) {
    msg << "max_starts: with no time cap (time_cap = 0) a count of starts must bound the solve";
  } else if (!positive(tolerance)) {
    msg << "tolerance: must be finite and > 0, got " << tolerance;
  } else if (!(rotation_tolerance >= 0 && std::isfinite(rotation_tolerance))) {
    msg << "rotation_tolerance: must be finite and >= 0, got " << rotation_tolerance;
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

Solutions solve_with_restarts(const LocalIk& local, const Eigen::VectorXd& target_in,
                              const RestartOptions& options) {
  const auto t0 = Clock::now();
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  const Robot& robot = local.robot();
  const Eigen::VectorXd target = detail::checked_target(robot, target_in, "target");
  const int n = robot.dof();
  const Eigen::VectorXd lo = robot.lower_limits(), hi = robot.upper_limits();
  for (std::size_t i = 0; i < options.first_starts.size(); ++i) {
    const Eigen::VectorXd& q = options.first_starts[i];
    if (q.size() != n || !q.allFinite()) {
      throw std::invalid_argument("first_starts[" + std::to_string(i) + "]: expected " +
                                  std::to_string(n) + " finite values");
    }
  }

  // Per-target stream: the same seed and target give the same starts.
  Rng rng(stream_seed(options.seed, StreamDomain::kRestartStarts,
                      pose_hash(target.data(), static_cast<int>(target.size()))));
  Solutions out;
  out.pose = target;
  out.summary.termination = SolveTermination::kStartBudget;
  Solution best;
  Eigen::VectorXd start(n), theta(n);
  const int num_first = static_cast<int>(options.first_starts.size());
  const std::vector<Eigen::VectorXd> preferred = local.preferred_starts(target.data(), options.k);
  const int num_given = num_first + static_cast<int>(preferred.size());
  const bool split = options.rotation_tolerance > 0;
  // s counts starts of the sequence (first, preferred, mid, random); a
  // continued run of a first start stays at its s.
  int continued = 0;
  Eigen::VectorXd origin(n);  // the start a chain of continued runs began at
  double origin_error = -1;
  for (int s = 0, runs = 0; runs < options.max_starts; ++runs) {
    if (continued > 0) {
      start = theta;  // where the last run of this first start stopped
    } else if (s < num_first) {
      start = options.first_starts[static_cast<std::size_t>(s)].cwiseMax(lo).cwiseMin(hi);
    } else if (s < num_given) {
      start = preferred[static_cast<std::size_t>(s - num_first)];
    } else if (s == 0 && options.first_from_mid) {
      start = mid_limits(robot);
    } else {
      uniform_within_limits(robot, rng, start.data());
    }
    const auto ts = Clock::now();
    const LocalRun run = local.run(target.data(), start.data(), theta.data());
    const auto te = Clock::now();
    if (continued == 0) {
      origin = start;
      origin_error = run.start_error;
    }
    ++out.summary.starts;
    double position = -1, rotation = -1;
    if (split) split_pose_error(robot, theta.data(), target.data(), &position, &rotation);
    const bool close = split
                           ? position <= options.tolerance && rotation <= options.rotation_tolerance
                           : run.error <= options.tolerance;
    const bool ok = close && within_robot_limits(robot, theta.data());
    const bool distinct = ok && is_distinct(out.solutions, theta, options.distinct);
    const bool accepted = distinct && (!options.accept || options.accept(theta));
    if (distinct && !accepted) ++out.summary.rejected;
    Solution* record = nullptr;
    if (accepted) {
      out.solutions.emplace_back();
      record = &out.solutions.back();
    } else if (!accepted && (best.error < 0 || run.error < best.error)) {
      record = &best;
    }
    if (record) {
      record->seed = origin;
      record->seed_error = origin_error;
      record->joints = theta;
      record->error = run.error;
      record->converged = accepted;
      record->iterations = run.iterations;
      record->termination = run.termination;
      record->seconds = seconds_between(ts, te);
    }
    if (out.size() >= options.k) {
      out.summary.termination = SolveTermination::kFoundK;
      break;
    }
    if (s < num_first && !close && continued + 1 < options.first_start_runs) {
      ++continued;
    } else {
      continued = 0;
      ++s;
    }
    if (options.time_cap > 0 && seconds_between(t0, te) >= options.time_cap) {
      out.summary.termination = SolveTermination::kTimeCap;
      break;
    }
  }
  if (out.solutions.empty() && best.error >= 0) out.solutions.push_back(std::move(best));
  for (Solution& x : out.solutions) {
    split_pose_error(robot, x.joints.data(), target.data(), &x.position_error, &x.rotation_error);
  }
  out.seconds = seconds_between(t0, Clock::now());
  return out;
}

}  // namespace innik
