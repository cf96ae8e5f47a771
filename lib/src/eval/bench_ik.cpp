#include "innik/eval/bench_ik.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "innik/core/quantile.hpp"
#include "innik/core/random.hpp"
#include "innik/core/random_streams.hpp"
#include "innik/robot/prior.hpp"

namespace innik {

bool BenchIkOptions::is_valid(std::string* why) const {
  std::ostringstream msg;
  if (targets < 1) {
    msg << "targets: must be >= 1, got " << targets;
  } else if (!(timeout > 0) || !std::isfinite(timeout)) {
    msg << "timeout: must be finite and > 0, got " << timeout;
  } else if (!(tolerance > 0) || !std::isfinite(tolerance)) {
    msg << "tolerance: must be finite and > 0, got " << tolerance;
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

std::vector<Eigen::VectorXd> bench_ik_targets(const Robot& robot, int count, std::uint64_t seed) {
  if (count < 1) throw std::invalid_argument("targets: must be >= 1");
  Rng rng(stream_seed(seed, StreamDomain::kBenchTargets));
  std::vector<Eigen::VectorXd> targets;
  targets.reserve(static_cast<std::size_t>(count));
  Eigen::VectorXd theta(robot.dof());
  for (int i = 0; i < count; ++i) {
    uniform_within_limits(robot, rng, theta.data());
    targets.push_back(robot.forward(theta));
  }
  return targets;
}

BenchIkRow bench_ik_row(const LocalIk& local, const std::string& name,
                        const std::vector<Eigen::VectorXd>& targets, const BenchIkOptions& options,
                        bool restarts) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  RestartOptions ro;
  ro.k = 1;
  ro.time_cap = options.timeout;
  ro.tolerance = options.tolerance;
  ro.first_from_mid = true;
  ro.max_starts = restarts ? ro.max_starts : 1;
  const Robot& robot = local.robot();
  BenchIkRow row;
  row.solver = name;
  row.targets = static_cast<int>(targets.size());
  std::vector<double> ms;
  ms.reserve(targets.size());
  double sum = 0;
  for (const Eigen::VectorXd& target : targets) {
    const Solutions s = solve_with_restarts(local, target, ro);
    const double t = 1e3 * s.seconds;
    ms.push_back(t);
    sum += t;
    if (s.num_converged() == 0) continue;
    // The guard: recompute the error here; a solver's own claim is not taken.
    const Solution& sol = s.solutions.front();
    double p = 0, r = 0;
    split_pose_error(robot, sol.joints.data(), target.data(), &p, &r);
    const bool ok =
        std::hypot(p, r) <= options.tolerance && within_robot_limits(robot, sol.joints.data());
    if (!ok) continue;
    ++row.solved;
    row.max_position_error = std::max(row.max_position_error, p);
    row.max_rotation_error = std::max(row.max_rotation_error, r);
  }
  row.success = static_cast<double>(row.solved) / row.targets;
  row.mean_ms = sum / row.targets;
  row.median_ms = quantile(ms, 0.5);
  row.p99_ms = quantile(std::move(ms), 0.99);
  return row;
}

DistinctRow distinct_row(const LocalIk& local, const std::string& name,
                         const std::vector<Eigen::VectorXd>& targets, int k, double time_cap,
                         double tolerance) {
  if (targets.empty()) throw std::invalid_argument("targets: empty");
  RestartOptions ro;
  ro.k = k;
  ro.time_cap = time_cap;
  ro.tolerance = tolerance;
  const Robot& robot = local.robot();
  DistinctRow row;
  row.solver = name;
  row.targets = static_cast<int>(targets.size());
  row.k = k;
  std::vector<double> ms;
  double diversity_sum = 0;
  int diversity_count = 0;
  for (const Eigen::VectorXd& target : targets) {
    const Solutions s = solve_with_restarts(local, target, ro);
    ms.push_back(1e3 * s.seconds);
    std::vector<const Eigen::VectorXd*> found;
    for (const Solution& x : s.solutions) {
      if (!x.converged) continue;
      double p = 0, r = 0;
      split_pose_error(robot, x.joints.data(), target.data(), &p, &r);
      // The guard: a claimed solution that misses is not counted.
      if (std::hypot(p, r) > tolerance || !within_robot_limits(robot, x.joints.data())) continue;
      row.max_position_error = std::max(row.max_position_error, p);
      row.max_rotation_error = std::max(row.max_rotation_error, r);
      found.push_back(&x.joints);
    }
    row.success += !found.empty();
    row.all_k += static_cast<int>(found.size()) >= k;
    row.mean_found += static_cast<double>(found.size());
    if (found.size() >= 2) {
      double sum = 0;
      int pairs = 0;
      for (std::size_t a = 0; a < found.size(); ++a) {
        for (std::size_t b = 0; b < a; ++b, ++pairs) sum += (*found[a] - *found[b]).norm();
      }
      diversity_sum += sum / pairs;
      ++diversity_count;
    }
  }
  const double n = static_cast<double>(targets.size());
  row.success /= n;
  row.all_k /= n;
  row.mean_found /= n;
  row.diversity = diversity_count ? diversity_sum / diversity_count : 0.0;
  double total = 0;
  for (double t : ms) total += t;
  row.mean_ms = total / n;
  row.median_ms = quantile(ms, 0.5);
  row.p99_ms = quantile(std::move(ms), 0.99);
  return row;
}

}  // namespace innik
