#include "innik/eval/radius_bands.hpp"

#include "innik/core/random_streams.hpp"
#include "innik/eval/seed_samples.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace innik {

RowMatrixXd uniform_workspace_targets(const Robot& robot, std::int64_t count, std::uint64_t seed,
                                      const RowMatrixXd* support, std::int64_t min_count) {
  const auto* planar = dynamic_cast<const PlanarChain*>(&robot);
  if (!planar) throw std::invalid_argument("robot: uniform workspace targets need a planar arm");
  if (count < 1) throw std::invalid_argument("count: must be >= 1");
  const auto& l = planar->link_lengths();
  double sum = 0, longest = 0;
  for (double v : l) {
    sum += v;
    longest = std::max(longest, v);
  }
  const double inner = std::max(0.0, 2 * longest - sum);
  constexpr int kGrid = 64;
  auto cell = [&](double x, double y) {
    const int i = std::clamp(static_cast<int>((x + sum) / (2 * sum) * kGrid), 0, kGrid - 1);
    const int j = std::clamp(static_cast<int>((y + sum) / (2 * sum) * kGrid), 0, kGrid - 1);
    return i * kGrid + j;
  };
  std::vector<std::int64_t> counts(kGrid * kGrid, 0);
  if (support) {
    for (Eigen::Index r = 0; r < support->rows(); ++r)
      ++counts[cell((*support)(r, 0), (*support)(r, 1))];
    if (*std::max_element(counts.begin(), counts.end()) < min_count) {
      throw std::invalid_argument("support: no grid cell holds " + std::to_string(min_count) +
                                  " poses");
    }
  }
  Rng rng(stream_seed(seed, StreamDomain::kWorkspaceTargets));
  RowMatrixXd out(count, 2);
  for (std::int64_t i = 0; i < count;) {
    // Uniform by area: r² uniform between inner² and sum².
    const double r = std::sqrt(inner * inner + rng.uniform() * (sum * sum - inner * inner));
    const double a = 2 * M_PI * rng.uniform();
    const double x = r * std::cos(a), y = r * std::sin(a);
    if (support && counts[cell(x, y)] < min_count) continue;
    out(i, 0) = x;
    out(i, 1) = y;
    ++i;
  }
  return out;
}

RadiusBandReport radius_band_errors(const IkSolver& solver, const RowMatrixXd& poses, int k,
                                    const std::vector<double>& edges) {
  if (edges.empty() || !std::is_sorted(edges.begin(), edges.end())) {
    throw std::invalid_argument("edges: must be non-empty and ascending");
  }
  if (k < 1) throw std::invalid_argument("k: must be >= 1");
  const Robot& robot = solver.model().robot();
  const Eigen::Index P = poses.rows();
  const int m = robot.pose_dim();
  const RowMatrixXd thetas = unrefined_seeds(solver, poses, k);
  const RowMatrixXd targets = repeat_rows(poses, k);
  std::vector<int> band(static_cast<std::size_t>(P * k));
  for (Eigen::Index i = 0; i < P; ++i) {
    const double radius = poses.row(i).head(std::min(m, 3)).norm();
    const int b =
        static_cast<int>(std::upper_bound(edges.begin(), edges.end(), radius) - edges.begin()) - 1;
    for (int j = 0; j < k; ++j) band[i * k + j] = b;
  }
  RadiusBandReport r;
  r.overall = ik_error_stats(robot, thetas, targets);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    RadiusBand rb;
    rb.lower = edges[e];
    rb.upper = e + 1 < edges.size() ? edges[e + 1] : std::numeric_limits<double>::infinity();
    std::vector<Eigen::Index> rows;
    for (Eigen::Index i = 0; i < P * k; ++i) {
      if (band[i] == static_cast<int>(e)) rows.push_back(i);
    }
    rb.targets = static_cast<std::int64_t>(rows.size()) / k;
    if (!rows.empty())
      rb.stats = ik_error_stats(robot, thetas(rows, Eigen::all), targets(rows, Eigen::all));
    r.bands.push_back(rb);
  }
  return r;
}

}  // namespace innik
