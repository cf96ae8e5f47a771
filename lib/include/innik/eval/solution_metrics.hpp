// Metrics over the Solutions that every solver returns (solutions.hpp): success
// rate, solve times, diversity of the k solutions of a pose, and posterior
// fidelity against a rejection-sampled reference posterior. `innik compare`
// reports them side by side for the INN, Newton–Raphson and lookup solvers.
//
// Joint-space distances wrap every angle difference to (−π, π]: a revolute
// joint at 3.1 rad and one at −3.1 rad are 0.083 rad apart, not 6.2. About a
// third of Newton–Raphson solutions leave (−π, π] (nothing keeps the
// iteration there), so unwrapped distances would count equal configurations
// as far apart.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "innik/core/quantile.hpp"

#include "innik/density/mmd.hpp"
#include "innik/robot/kinematics.hpp"
#include "innik/robot/prior.hpp"
#include "innik/solve/solutions.hpp"

namespace innik {

// ---------------------------------------------------------------- angles

// a (rad) wrapped to (−π, π]: a − 2π·j for the integer j that lands there.
// Non-finite a comes back as NaN.
double wrap_angle(double a);
// wrap_angle of every entry.
Eigen::VectorXd wrap_angles(const Eigen::VectorXd& theta);
// ‖wrap(a − b)‖ (rad): the Euclidean norm of the wrapped per-joint
// differences, the shortest distance on the torus of joint angles. Throws
// std::invalid_argument naming "b" when the sizes differ.
double wrapped_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b);

// ---------------------------------------------------------------- success

// "Success" is the metrics' name: a solution's error is within a threshold
// (length unit), whatever the solver says. 1e-6 for a usable solution, 1e-9
// for one at the solvers' default tolerance. "Converged" is the solvers'
// name for error <= RefineOptions::tolerance (and within the limits):
// is_converged() in solve/refine.hpp. The two are counted apart so that a
// solver's own claim is checked against a threshold it does not choose.
inline constexpr double kSuccessThreshold = 1e-6;
inline constexpr double kStrictSuccessThreshold = 1e-9;

struct SuccessRate {
  double threshold = -1;       // length unit
  std::int64_t solutions = 0;  // solutions counted (all k of every pose)
  std::int64_t poses = 0;      // poses counted
  // Fraction of solutions with error <= threshold (Solution::error, the
  // refined error; a non-finite error fails). NaN when there are none.
  double solution_rate = std::numeric_limits<double>::quiet_NaN();
  // Fraction of poses with at least one such solution. NaN when no poses.
  double pose_rate = std::numeric_limits<double>::quiet_NaN();
};

// Success of every solution of every pose at one threshold (> 0, finite;
// otherwise throws std::invalid_argument naming "threshold").
SuccessRate success_rate(const std::vector<Solutions>& results, double threshold);

// sqrt(mean Solution::error²) over all solutions of all poses (length unit);
// for a solver that does not refine this is the unrefined (paper's) RMSE.
// NaN when there are no solutions.
double solution_rmse(const std::vector<Solutions>& results);

// ---------------------------------------------------------------- times

struct TimeStats {
  std::int64_t count = 0;  // timings (negative seconds, i.e. unset, are skipped)
  double median_us = std::numeric_limits<double>::quiet_NaN();
  double p99_us = std::numeric_limits<double>::quiet_NaN();
};

struct SolveTimes {
  TimeStats per_pose;      // of Solutions::seconds: a whole solve(pose, k)
  TimeStats per_solution;  // of Solution::seconds: one solution's share
};

SolveTimes solve_times(const std::vector<Solutions>& results);

// ---------------------------------------------------------------- diversity

struct Diversity {
  // Mean of ‖wrap(θ_i − θ_j)‖ over the pairs i < j of the k solutions' joints
  // (rad). 0 when all solutions coincide.
  double mean_pairwise = std::numeric_limits<double>::quiet_NaN();
  // Mean over i of min_{j≠i} ‖wrap(θ_i − θ_j)‖ (rad): low when solutions come
  // in near-duplicate pairs even if the pairs are spread out.
  double mean_nearest = std::numeric_limits<double>::quiet_NaN();
  // Poses that entered (for the average over poses; 1 or 0 for one pose).
  std::int64_t poses = 0;
};

// Diversity of one pose's solutions, using Solution::joints (every solution,
// converged or not; rows with non-finite joints are left out). NaN fields and
// poses = 0 when fewer than 2 solutions remain.
Diversity diversity(const Solutions& solutions);
// The per-pose figures averaged over the poses where they are defined.
Diversity mean_diversity(const std::vector<Solutions>& results);

// ---------------------------------------------------------------- posterior

// Posterior fidelity: how closely a solver's k solutions for a target x*
// follow the posterior p(θ | x*) ∝ prior(θ) restricted to the solution set
// (the distribution the INN is trained to sample, paper Sec. 3).
//
// The reference is rejection sampling: N joint vectors θ ~ prior are drawn
// once; a target's reference sample is every θ with ‖fk(θ) − x*‖ < r, i.e. the
// prior restricted to an r-neighbourhood of the solution set, which tends to
// p(θ | x*) as r → 0. Defaults: N = 4·10⁶, r = 0.02 (length unit; 0.8 % of the
// paper arms' reach of 2.5), at most 500 samples kept per target (the first
// in draw order: a uniform random subset). At the defaults, targets
// fk(θ), θ ~ prior, of paper_arm(4) get a median of about 2400 accepted
// samples (5 % of them fewer than 190; targets far out on the workspace's rim,
// where the prior puts little mass, can get none).
//
// The score is the unbiased MMD² estimator (Gretton et al. 2012, Eq. 3; see
// mmd.hpp) between the k solutions (Solution::joints) and the reference
// sample, both wrapped to (−π, π], under the inverse multiquadric kernel
// k(a, b) = Σ_h h² / (h² + ‖a − b‖²) with squared widths h² = {0.05, 0.2,
// 0.9} rad² (h ≈ 0.22, 0.45, 0.95 rad; kPosteriorMmdWidths). Lower is better;
// it has expectation 0 for a solver sampling the posterior exactly and can
// then come out slightly negative. k identical solutions get the kernel's
// largest solution–solution term (3, one per width), so they score far
// above a spread sample however well placed they are. Skipped (NaN) when fewer than
// kMinReferenceSamples reference samples fall within r, or fewer than 2
// solutions have finite joints.
// The kernel sees wrapped coordinates, so two angles either side of ±π count
// as far apart; under the paper's prior (σ = 0.5 rad) reference samples lie
// within ±2 rad, so this only penalises solutions that sit there.
inline const std::vector<double> kPosteriorMmdWidths = kBackwardMmdWidths;  // 0.05, 0.2, 0.9
inline constexpr int kMinReferenceSamples = 10;

struct ReferencePosteriorOptions {
  // N, prior draws (>= 1, < 2^32). Memory N·(dof + pose_dim)·8 bytes (192 MB
  // for 4 joints at the default), build time about 0.7 s per 10⁶ draws (one core).
  // Lower it for tests; raise it (with a smaller radius) for a sharper
  // reference.
  std::int64_t samples = 4000000;
  // r (length unit), > 0 and finite. Smaller: closer to the exact posterior
  // but fewer accepted samples per target (the count scales with N·r²).
  double radius = 0.02;
  // Reference samples kept per target, >= kMinReferenceSamples, or 0 for all.
  // The cost of preparing a target grows with its square.
  std::int64_t max_per_target = 500;
  // Seed of the prior draws. The draws use their own derived stream, so the
  // same seed as a dataset's does not reproduce its training samples.
  std::uint64_t seed = 0;

  // False, with the reason in *why (when not null), naming the field.
  bool is_valid(std::string* why) const;
};

// The reference sample of one target, prepared for repeated scoring: the
// wrapped samples and the sample-sample term of the unbiased estimator,
// computed once (O(m²)), so each score costs O(k·m + k²).
class PosteriorTarget {
 public:
  // reference: m×dof joint vectors (rad; wrapped here). in_radius: how many
  // fell within r before any cap (informational). Throws
  // std::invalid_argument naming "reference" (no columns, non-finite) or
  // "widths_sq" (empty, or a value not positive and finite).
  explicit PosteriorTarget(const RowMatrixXd& reference,
                           const std::vector<double>& widths_sq = kPosteriorMmdWidths,
                           std::int64_t in_radius = -1);

  // True when the reference has >= kMinReferenceSamples samples.
  bool defined() const { return reference_.rows() >= kMinReferenceSamples; }
  Eigen::Index size() const { return reference_.rows(); }
  std::int64_t in_radius() const { return in_radius_; }
  const RowMatrixXd& reference() const { return reference_; }  // wrapped

  // The unbiased MMD² of solutions against the reference (see above); NaN
  // when skipped. Equals posterior_mmd(solutions, reference) up to rounding.
  // Throws std::invalid_argument naming "solutions" when their joint count
  // differs from the reference's.
  double mmd(const Solutions& solutions) const;

 private:
  RowMatrixXd reference_;
  std::vector<double> widths_sq_;
  std::int64_t in_radius_ = -1;
  double yy_term_ = std::numeric_limits<double>::quiet_NaN();
};

// The same score computed directly with mmd2 (mmd.hpp): for one-off use and as
// the definition PosteriorTarget::mmd is tested against.
double posterior_mmd(const Solutions& solutions, const RowMatrixXd& reference,
                     const std::vector<double>& widths_sq = kPosteriorMmdWidths);

// N prior draws and a k-d tree over their poses (nanoflann), built once per
// robot and prior; then any number of targets. Immutable after construction
// and thread-safe.
class ReferencePosterior {
 public:
  // Throws std::invalid_argument naming "robot" (null), "prior" (dof differs
  // from the robot's) or the invalid option.
  ReferencePosterior(std::shared_ptr<const Robot> robot, JointPrior prior,
                     ReferencePosteriorOptions options = {});
  ~ReferencePosterior();
  ReferencePosterior(ReferencePosterior&&) noexcept;
  ReferencePosterior& operator=(ReferencePosterior&&) noexcept;

  // The joint vectors θ (as drawn, rad; not wrapped) of the draws with
  // ‖fk(θ) − pose‖ < radius, in draw order, at most max_per_target of them
  // (count × dof). *in_radius (when not null) gets the count before the cap.
  // Throws std::invalid_argument naming "pose" (wrong size or non-finite).
  RowMatrixXd samples_near(const Eigen::VectorXd& pose, std::int64_t* in_radius = nullptr) const;
  // samples_near, prepared for scoring.
  PosteriorTarget target(const Eigen::VectorXd& pose,
                         const std::vector<double>& widths_sq = kPosteriorMmdWidths) const;

  const Robot& robot() const;
  const ReferencePosteriorOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ---------------------------------------------------------------- summary

// Everything `innik compare` reports for one solver over a set of poses.
struct SolutionReport {
  std::int64_t poses = 0;
  std::int64_t solutions = 0;
  SuccessRate success;                                     // at kSuccessThreshold
  SuccessRate success_strict;                              // at kStrictSuccessThreshold
  double rmse = std::numeric_limits<double>::quiet_NaN();  // solution_rmse
  SolveTimes times;
  Diversity diversity;  // mean_diversity
  // Mean of PosteriorTarget::mmd over the poses where it is defined; NaN
  // when none (or no targets given).
  double posterior_mmd = std::numeric_limits<double>::quiet_NaN();
  std::int64_t posterior_poses = 0;  // poses that entered posterior_mmd
};

// targets, when not null, holds one PosteriorTarget per element of results
// (same order); otherwise throws std::invalid_argument naming "targets".
SolutionReport summarize_solutions(const std::vector<Solutions>& results,
                                   const std::vector<PosteriorTarget>* targets = nullptr);

}  // namespace innik
