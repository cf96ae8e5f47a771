// IkSolver: the product's entry point, solve(pose, k).
//
// k latent vectors drawn from the model's ex-post density go through the
// inverse INN in one k-row pass and give k diverse seeds θ̂ (their error is
// reported: the paper's unrefined figure); Ceres least-squares refinement
// (refine.hpp) then tightens each seed to the solver's tolerance.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "innik/model/model.hpp"
#include "innik/nn/conditional_sampling.hpp"
#include "innik/solve/refine.hpp"
#include "innik/solve/solutions.hpp"

namespace innik {

// Largest latent temperature a solver takes: the network runs in float, and
// z ~ N(0, τ²I) beyond this overflows it (1e300 gave NaN joints).
inline constexpr double kMaxTemperature = 100;

struct SolveOptions {
  bool refine_seeds = true;  // false: the INN alone (solutions = seeds)
  RefineOptions refine;      // tolerance, iterations, backend, seed pull
  std::uint64_t seed = 0;    // latent draws; with the pose it fixes the result
  // Conditional models: latents z ~ N(0, τ²I) (IKFlow: τ < 1 trades
  // diversity for accuracy), in (0, kMaxTemperature]. Ex-post models ignore it.
  double temperature = 1.0;
  bool is_valid(std::string* why) const;
};

// Scratch memory of solve(pose, k, out, ws): one per thread, sized on first
// use and reused by later calls.
struct SolveWorkspace {
  RowMatrixXd z;            // k latent draws
  Eigen::VectorXd features;  // the pose's features (the pose on a planar arm)
  RowMat<float> in, seeds;  // [features, z] and the inverse pass's θ̂ (padded)
  Inn<float>::Workspace inn;
  ConditionalSampleWorkspace conditional;
};

// Immutable after construction; solve() and solve_batch() are const and
// thread-safe: every call uses its own workspace and a random stream derived
// from (options.seed, pose), so results do not depend on threads or order.
class IkSolver {
 public:
  // Throws std::invalid_argument naming "model" (null or inconsistent) or
  // the invalid option.
  explicit IkSolver(std::shared_ptr<const IkModel> model, SolveOptions options = {});
  // The same, and checks that the model was trained for `robot` (same
  // kinematics); throws std::invalid_argument naming "model" otherwise.
  IkSolver(std::shared_ptr<const IkModel> model, const Robot& robot, SolveOptions options = {});

  // k solutions for the target pose (pose_dim values). Throws
  // std::invalid_argument naming "pose" (wrong size, NaN or infinite) or "k"
  // (k < 1 or k > kMaxSolutions). A target out of reach is not an error: its
  // solutions come back with converged = false and their best errors.
  Solutions solve(const Eigen::VectorXd& pose, int k) const;

  // The same into out, reusing its memory and ws's: the hot path for many
  // calls on one thread. With a marginal density, a planar pose and 3–7
  // joints (TinySolver's fixed sizes, refine_backends.cpp), a call with the k of the
  // previous one allocates nothing (tests/solve/no_alloc_test.cpp).
  void solve(const Eigen::VectorXd& pose, int k, Solutions& out, SolveWorkspace& ws) const;

  // solve() for every row of poses (P×pose_dim), spread over `threads`
  // threads (0: all cores). Element i equals solve(poses.row(i), k).
  std::vector<Solutions> solve_batch(const RowMatrixXd& poses, int k, int threads = 0) const;

  const IkModel& model() const { return *model_; }
  const SolveOptions& options() const { return options_; }

 private:
  std::shared_ptr<const IkModel> model_;
  SolveOptions options_;
};

}  // namespace innik
