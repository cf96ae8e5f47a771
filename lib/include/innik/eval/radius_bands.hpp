// The unrefined error per band of target radius |x| (issue 16): the paper's
// test poses lie almost all near full reach, so its headline RMSE hides how
// a model does near the base. Planar arms: targets drawn uniformly over the
// workspace as well as the paper's, reported in the bands |x| < 1, 1–2, > 2.
#pragma once

#include <cstdint>
#include <vector>

#include "innik/eval/metrics.hpp"
#include "innik/solve/solver.hpp"

namespace innik {

struct RadiusBand {
  double lower = 0, upper = 0;  // lower <= |x| < upper
  std::int64_t targets = 0;
  IkErrorStats stats;  // over targets × k unrefined seeds
};

struct RadiusBandReport {
  IkErrorStats overall;
  std::vector<RadiusBand> bands;
};

// Targets uniform by area over a planar arm's workspace: the annulus
// max(0, 2·max l − Σl) <= |x| <= Σl, restricted, when `support` is given, to
// where its poses lie: cells of a 64×64 grid over the annulus's square
// holding at least min_count of them (default: any training pose). The paper's prior (std 0.5 rad
// per joint) almost never reaches behind the base; p(θ | x) there is not what a model of that data
// can learn, so the reachable disc is not the test. Throws std::invalid_argument naming "robot"
// (not a PlanarChain), "count"
// (< 1) or "support" (no cell holds min_count poses).
RowMatrixXd uniform_workspace_targets(const Robot& robot, std::int64_t count, std::uint64_t seed,
                                      const RowMatrixXd* support = nullptr,
                                      std::int64_t min_count = 1);

// The solver's unrefined seeds (its options' refine_seeds is ignored) for
// every pose, k each, overall and per band of edges (ascending; the last
// band is open above). Throws std::invalid_argument naming "edges" or "k".
RadiusBandReport radius_band_errors(const IkSolver& solver, const RowMatrixXd& poses, int k,
                                    const std::vector<double>& edges = {0.0, 1.0, 2.0});

}  // namespace innik
