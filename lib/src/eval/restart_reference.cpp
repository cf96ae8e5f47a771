#include "innik/eval/restart_reference.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "innik/core/random_streams.hpp"
#include "innik/solve/restarts.hpp"

namespace innik {

bool RestartReferenceOptions::is_valid(std::string* why) const {
  auto fail = [&](const std::string& msg) {
    if (why) *why = msg;
    return false;
  };
  if (solutions < kMinReferenceSamples) {
    return fail("solutions: must be >= " + std::to_string(kMinReferenceSamples));
  }
  if (!(tolerance > 0)) return fail("tolerance: must be > 0");
  if (!(distinct > 0)) return fail("distinct: must be > 0");
  if (!(time_cap > 0)) return fail("time_cap: must be > 0");
  return true;
}

RowMatrixXd restart_reference(const std::shared_ptr<const Robot>& robot,
                              const Eigen::VectorXd& target,
                              const RestartReferenceOptions& options, std::uint64_t draw) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  if (!robot) throw std::invalid_argument("robot: must not be null");
  RestartOptions r;
  r.k = options.solutions;
  r.time_cap = options.time_cap;
  r.tolerance = options.tolerance;
  r.distinct = options.distinct;
  // Every start random: the mid-limit one would put the same solution in
  // each draw.
  r.first_from_mid = false;
  r.seed = stream_seed(options.seed, StreamDomain::kRestartReference, draw);
  const auto local = make_bounded_lm_ik(robot, options.tolerance);
  const Solutions s = solve_with_restarts(*local, target, r);
  RowMatrixXd out(s.num_converged(), robot->dof());
  Eigen::Index row = 0;
  for (const Solution& x : s.solutions) {
    if (x.converged) out.row(row++) = x.joints.transpose();
  }
  return out;
}

RestartMmd restart_mmd(const std::vector<PosteriorTarget>& references,
                       const RowMatrixXd& samples) {
  const auto P = static_cast<Eigen::Index>(references.size());
  if (P == 0) throw std::invalid_argument("references: must not be empty");
  if (samples.rows() % P != 0 || samples.rows() == 0) {
    throw std::invalid_argument("samples: " + std::to_string(samples.rows()) +
                                " rows are not k per target for " + std::to_string(P) +
                                " targets");
  }
  const Eigen::Index k = samples.rows() / P;
  RestartMmd out;
  double sum = 0;
  Solutions s;
  for (Eigen::Index i = 0; i < P; ++i) {
    const PosteriorTarget& ref = references[static_cast<std::size_t>(i)];
    if (!ref.defined()) continue;
    s.solutions.assign(static_cast<std::size_t>(k), Solution{});
    for (Eigen::Index j = 0; j < k; ++j) {
      s.solutions[static_cast<std::size_t>(j)].joints = samples.row(i * k + j).transpose();
    }
    const double m = ref.mmd(s);
    if (std::isnan(m)) continue;
    sum += m;
    ++out.targets;
  }
  if (out.targets > 0) out.mmd = sum / double(out.targets);
  return out;
}

}  // namespace innik
