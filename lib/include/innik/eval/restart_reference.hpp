// Posterior fidelity on spatial arms, as IKFlow measures it: a target's
// reference solution set is many distinct exact solutions from the restart
// loop (bounded LM from uniform random starts within the limits), and a
// sampler's joint vectors are scored against it with the posterior MMD of
// solution_metrics.hpp (same kernel and widths).
//
// How the reference differs from the true posterior p(θ | x*) ∝ prior(θ) on
// the solution set: the restart loop weights each part of the set by the
// share of random starts whose LM run ends there (its basin), not by the
// prior density times the set's volume factor 1 / sqrt(det J Jᵀ); the two
// agree only where basins are even. Solutions closer than `distinct` to an
// earlier one are dropped, which thins dense parts. So the score says how
// well a sampler covers the set the way restarts do; a second independent
// restart sample of the same size (restart_reference with draw 1) gives the
// floor a perfect sampler of this reference would reach.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "innik/core/matrix.hpp"
#include "innik/eval/solution_metrics.hpp"
#include "innik/robot/kinematics.hpp"

namespace innik {

struct RestartReferenceOptions {
  int solutions = 200;     // distinct solutions per target, >= kMinReferenceSamples
  double tolerance = 1e-6;  // converged: ‖e‖ <= tolerance within the limits, > 0
  double distinct = 1e-2;   // rad: two solutions closer than this count as one, > 0
  double time_cap = 2.0;    // s per target, > 0 (a target may end with fewer)
  std::uint64_t seed = 0;

  // False, with the reason in *why (when not null), naming the field.
  bool is_valid(std::string* why) const;
};

// Up to options.solutions distinct converged solutions for target (count ×
// dof, in the order found; fewer when the time cap ends the loop, none for
// an unreachable target). draw: which independent sample (0 for the
// reference, 1 for the floor). Throws std::invalid_argument naming "robot"
// (null), "target" (size, non-finite) or the invalid option.
RowMatrixXd restart_reference(const std::shared_ptr<const Robot>& robot,
                              const Eigen::VectorXd& target,
                              const RestartReferenceOptions& options, std::uint64_t draw = 0);

// The posterior MMD of a sampler's joint vectors against restart references.
struct RestartMmd {
  double mmd = std::numeric_limits<double>::quiet_NaN();  // mean over the targets that entered
  std::int64_t targets = 0;  // targets with a defined reference and >= 2 samples
};

// For each target i, samples rows i·k .. i·k + k − 1 (k = samples.rows() /
// references.size()) against that target's reference. Throws
// std::invalid_argument naming "references" or "samples" (sizes).
RestartMmd restart_mmd(const std::vector<PosteriorTarget>& references, const RowMatrixXd& samples);

}  // namespace innik
