// Model-free IK by restarts: one local method (bounded Levenberg–Marquardt,
// damped Newton–Raphson, SLSQP, KDL's solvers) run from the mid-limit
// configuration and then from uniform random starts within the joint
// limits until k distinct solutions are found or a time cap runs out
// (TRAC-IK's protocol; Beeson & Ames 2015). Every baseline and our own fast
// solver share this loop, so their rows in compare and bench-ik differ only
// in the local method.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "innik/robot/kinematics.hpp"
#include "innik/solve/refine.hpp"
#include "innik/solve/solutions.hpp"

namespace innik {

// Outcome of one local run.
struct LocalRun {
  double start_error = -1;  // ‖e(start)‖ (start clamped into the limits)
  double error = -1;        // ‖e(θ)‖ at the result (pose-error norm)
  int iterations = -1;
  // Why the method stopped, in refinement's terms; kReachedTolerance: it met
  // its own error target. Each Solution the restart loop returns carries it.
  RefineTermination termination = RefineTermination::kNotRun;
};

// One local IK method from one start. Implementations are immutable and
// thread-safe; run() does no validation (the restart loop does it).
class LocalIk {
 public:
  virtual ~LocalIk() = default;
  virtual std::string name() const = 0;
  virtual const Robot& robot() const = 0;
  // From start (dof, rad) towards target (pose_dim values); the result
  // (within the robot's limits) goes to theta (dof; may not alias start).
  virtual LocalRun run(const double* target, const double* start, double* theta) const = 0;
  // Starts the method brings for target, best first (a lookup table's
  // nearest rows: lookup_ik.hpp), tried before the loop's own; k is the
  // number of distinct solutions wanted. Default: none.
  virtual std::vector<Eigen::VectorXd> preferred_starts(const double* target, int k) const {
    (void)target;
    (void)k;
    return {};
  }
};

// The local methods (each in its own source file under lib/src/solve/).
// tolerance: stop once ‖e‖ <= tolerance (the robot's error units: m and rad
// for a spatial arm). max_iterations per start.
// Our box-constrained LM (refine() with RefineBackend::kBoundedLM).
std::unique_ptr<LocalIk> make_bounded_lm_ik(std::shared_ptr<const Robot> robot, double tolerance,
                                            int max_iterations = 100);
// Damped Newton–Raphson, step clamped, θ clamped to the limits after each
// step (NewtonRaphsonSolver::iterate): with restarts, TRAC-IK's "KDL-RR".
std::unique_ptr<LocalIk> make_newton_ik(std::shared_ptr<const Robot> robot, double tolerance,
                                        int max_iterations = 100, double damping = 1e-3);
// NLopt's LD_SLSQP on ½‖e‖² with the limits as bounds.
std::unique_ptr<LocalIk> make_slsqp_ik(std::shared_ptr<const Robot> robot, double tolerance,
                                       int max_evaluations = 200);

// refine() with options (its backend, seed pull, tolerance, iterations),
// bounded by the robot's limits. Throws std::invalid_argument naming
// "robot" (null) or the invalid option.
std::unique_ptr<LocalIk> make_refine_ik(std::shared_ptr<const Robot> robot,
                                        const RefineOptions& options);

// Largest wall-clock cap a solve accepts (s): a cap is for a control loop
// or a planner, and a larger one is a unit mistake (ms given as s).
inline constexpr double kMaxTimeCap = 3600;
// RestartOptions::max_starts when no count bounds the solve.
inline constexpr int kUnlimitedStarts = 1 << 30;

struct RestartOptions {
  // Distinct accepted solutions wanted, in [1, kMaxSolutions].
  int k = 1;
  // Wall-clock cap of the whole solve (s), in [0, kMaxTimeCap]; 0: none
  // (then max_starts must be below kUnlimitedStarts). The loop checks it
  // between local runs, so one run may overshoot it by its own length.
  double time_cap = 5e-3;
  // At most this many starts, >= 1 (1: the first start only).
  int max_starts = kUnlimitedStarts;
  // Converged: ‖e‖ <= tolerance and within limits, > 0; with
  // rotation_tolerance > 0 instead the position part <= tolerance and the
  // rotation part <= rotation_tolerance (split_pose_error).
  double tolerance = 1e-6;
  double rotation_tolerance = 0;
  // Two converged solutions are distinct when some joint differs by more
  // than this (rad or m), > 0.
  double distinct = 1e-2;
  // Starts tried before all others (solve_near: the current configuration),
  // each of dof finite values, clamped into the limits. A run from one that
  // does not converge is continued from where it stopped, up to
  // first_start_runs runs in all (>= 1), before the next start: a solution
  // near the start is worth more than a fresh start's (each run counts as a
  // start).
  std::vector<Eigen::VectorXd> first_starts;
  int first_start_runs = 1;
  // First start at the mid-limit configuration (0 for an unbounded joint),
  // as TRAC-IK's benchmark seeds every solver; then uniform within the
  // limits (uniform_within_limits, robot/prior.hpp). A method's preferred starts
  // (LocalIk::preferred_starts) come first and replace the mid-limit one.
  bool first_from_mid = true;
  // A predicate on each converged, distinct solution; the ones it refuses
  // do not count towards k (Solutions::summary.rejected). Empty: accept all.
  std::function<bool(const Eigen::VectorXd& joints)> accept;
  std::uint64_t seed = 0;

  bool is_valid(std::string* why) const;
};

// Up to k distinct accepted solutions for target (robot pose_dim values),
// in the order found; when none was accepted, the single best converged-or-
// not one (converged = false, its best error): an unreachable target is no
// error. Solution::error is the pose-error norm ‖e‖, with its position and
// rotation parts; Solutions::summary says why the loop stopped. Throws
// std::invalid_argument naming "target" (size, non-finite, a zero or far
// from unit quaternion of a full-pose target: pose_target.hpp) or the
// invalid option.
Solutions solve_with_restarts(const LocalIk& local, const Eigen::VectorXd& target,
                              const RestartOptions& options);

// The mid-limit configuration of robot.
Eigen::VectorXd mid_limits(const Robot& robot);
// Whether theta is within robot's limits.
bool within_robot_limits(const Robot& robot, const double* theta);

}  // namespace innik
