// The Newton–Raphson baseline (DESIGN.md): random starts from the joint
// prior, each iterated with damped least squares (Levenberg's damping of the
// Jacobian pseudo-inverse; Wampler 1986, Nakamura & Hanafusa 1986):
//
//   θ ← θ + Jᵀ (J Jᵀ + λ² I)⁻¹ (x* − f(θ)),
//
// the step clamped to a maximum norm. It returns the same Solutions type as
// the INN solver, so the two compare one for one.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "innik/robot/kinematics.hpp"
#include "innik/robot/prior.hpp"
#include "innik/solve/solutions.hpp"

namespace innik {

struct NewtonOptions {
  // λ > 0 (length unit). Small λ is nearly the pseudo-inverse (fast, almost
  // quadratic convergence away from singularities); larger λ steps more
  // cautiously near singular configurations (stretched or folded arm) at the
  // price of slower final convergence: each step leaves a residual fraction
  // λ² / (σ² + λ²) of the error along a singular direction σ of J.
  double damping = 1e-3;
  // Success: ‖fk(θ) − x*‖ <= tolerance (length unit), > 0.
  double tolerance = 1e-9;
  // Steps per start, >= 0 (0: report the start itself).
  int max_iterations = 100;
  // Largest ‖Δθ‖ of one step (rad), > 0. The linearisation behind the step
  // only holds near θ; far from the target or near a singularity the DLS
  // step grows up to ‖e‖ / (2λ) (hundreds of rad), which would throw θ to an
  // unrelated configuration and make convergence erratic. A clamp makes it a
  // trust-region-like walk; 0.5 rad keeps a step inside the region where
  // cos/sin are roughly linear yet crosses the workspace in a few steps.
  double max_step = 0.5;
  // Seed of the random starts (see NewtonRaphsonSolver::solve).
  std::uint64_t seed = 0;

  // False, with the reason in *why (when not null), naming the field.
  bool is_valid(std::string* why) const;
};

// Outcome of one iteration from a given start (NewtonRaphsonSolver::iterate).
struct NewtonRun {
  int iterations = -1;      // steps taken
  double start_error = -1;  // ‖fk(start) − x*‖ (start after clamping to limits)
  double error = -1;        // ‖fk(θ) − x*‖ at the result
};

// Immutable after construction; solve() and iterate() are const and keep no
// state, so one solver serves many threads.
class NewtonRaphsonSolver {
 public:
  // Upper bounds of the robot sizes iterate() handles on the stack without
  // allocating (solve()'s k: kMaxSolutions of solutions.hpp).
  static constexpr int kMaxDof = 64;
  static constexpr int kMaxPoseDim = 8;

  // Throws std::invalid_argument naming "robot" (null, or more than kMaxDof
  // joints / kMaxPoseDim pose values), "prior" (dof differs from the
  // robot's) or the invalid option.
  NewtonRaphsonSolver(std::shared_ptr<const Robot> robot, JointPrior prior,
                      NewtonOptions options = {});

  // k solutions for pose (robot().pose_dim() values), one per random start
  // θ0 ~ prior. The starts come from stream (options.seed, kNewtonStarts,
  // pose_hash) of random_streams.hpp: the same seed and pose give the same solutions
  // bit for bit, different poses get independent starts, and the first k
  // solutions of solve(pose, k + 1) are those of solve(pose, k).
  // Solution: seed = θ0, seed_error its error, joints/error the result,
  // converged = error <= tolerance (and within the prior's limits, which
  // clamp θ after every step when the prior has any), seconds = time of its
  // iteration. An unreachable pose is no error: solutions come back
  // converged = false with finite joints.
  // Throws std::invalid_argument naming "pose" (wrong size, NaN or inf) or
  // "k" (k < 1 or k > kMaxSolutions).
  Solutions solve(const Eigen::VectorXd& pose, int k) const;

  // Iterates from start (dof values, rad) towards pose (pose_dim values),
  // writing the result to theta (dof values; may alias start). No checks and
  // no allocation: the hot path under solve(), for callers that bring their
  // own starts.
  NewtonRun iterate(const double* pose, const double* start, double* theta) const;

  const Robot& robot() const { return *robot_; }
  const JointPrior& prior() const { return prior_; }
  const NewtonOptions& options() const { return options_; }

 private:
  std::shared_ptr<const Robot> robot_;
  JointPrior prior_;
  NewtonOptions options_;
};

}  // namespace innik
