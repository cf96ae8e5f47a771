#include "innik/eval/near_bench.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "innik/core/random_streams.hpp"
#include "innik/eval/solution_metrics.hpp"
#include "innik/robot/prior.hpp"

namespace innik {

bool NearBenchOptions::is_valid(std::string* why) const {
  std::ostringstream msg;
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (targets < 1) {
    msg << "targets: must be >= 1, got " << targets;
  } else if (!positive(max_move)) {
    msg << "max_move: must be finite and > 0, got " << max_move;
  } else if (!positive(within)) {
    msg << "within: must be finite and > 0, got " << within;
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

NearBenchRow near_bench(const Solver& solver, const NearBenchOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  const Robot& robot = solver.robot();
  const Eigen::VectorXd lo = robot.lower_limits(), hi = robot.upper_limits();
  Rng rng(stream_seed(options.seed, StreamDomain::kNearTargets));
  NearBenchRow row;
  row.targets = options.targets;
  std::vector<double> ms;
  ms.reserve(static_cast<std::size_t>(options.targets));
  Eigen::VectorXd q(robot.dof()), moved(robot.dof());
  for (int t = 0; t < options.targets; ++t) {
    uniform_within_limits(robot, rng, q.data());
    for (int j = 0; j < robot.dof(); ++j) {
      moved[j] = std::clamp(q[j] + options.max_move * (2 * rng.uniform() - 1), lo[j], hi[j]);
    }
    const Eigen::VectorXd pose = robot.forward(moved);
    const auto t0 = std::chrono::steady_clock::now();
    const Solutions s = solver.solve_near(pose, q, 1);
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    const Solution& first = s.solutions.front();
    if (!first.converged) continue;
    ++row.converged;
    const double distance = (first.joints - q).cwiseAbs().maxCoeff();
    row.max_distance = std::max(row.max_distance, distance);
    if (distance <= options.within) ++row.near;
  }
  row.share_near = static_cast<double>(row.near) / row.targets;
  double sum = 0;
  for (double x : ms) sum += x;
  row.mean_ms = sum / static_cast<double>(ms.size());
  row.median_ms = quantile(ms, 0.5);
  row.p99_ms = quantile(std::move(ms), 0.99);
  return row;
}

}  // namespace innik
