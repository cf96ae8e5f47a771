// Least-squares refinement of one IK seed with Ceres (DESIGN.md: the step
// after the INN's θ̂): minimise ½‖fk(θ) − pose‖² from the seed with
// Levenberg–Marquardt and the robot's analytic Jacobian.
//
// Ceres stays behind refine_backends.cpp; this header needs only the standard library.
#pragma once

#include <string>

#include "innik/robot/kinematics.hpp"
#include "innik/robot/prior.hpp"
#include "innik/solve/termination.hpp"

namespace innik {

// Which Ceres minimiser runs.
enum class RefineBackend {
  // ceres::TinySolver: Eigen-only Levenberg–Marquardt, no Problem to build;
  // several times faster on these small dense problems. Cannot take bounds.
  kTinySolver,  // "tiny"
  // ceres::Solve on a ceres::Problem (DENSE_QR): slower per call, but takes
  // the joint limits as parameter bounds.
  kCeresSolve,  // "ceres"
  // Our box-constrained Levenberg–Marquardt on Eigen (projected steps over
  // the joints not held on a bound; solve/bounded_lm.cpp): takes the limits
  // without a ceres::Problem, allocation-free. Used as is when limits are
  // in use (it is not replaced by kCeresSolve).
  kBoundedLM,  // "bounded"
};

struct RefineOptions {
  // kTinySolver unless bounds are needed. When the limits passed to refine()
  // have a finite bound and use_limits is true, refine() runs kCeresSolve in
  // place of kTinySolver (TinySolver has no bounds; kBoundedLM stays), and
  // says so in the summary's backend.
  RefineBackend backend = RefineBackend::kTinySolver;
  // Levenberg–Marquardt iterations (accepted and rejected steps both count),
  // >= 0. With seed_pull > 0 each of the two stages gets this many.
  int max_iterations = 100;
  // Success: ‖fk(θ*) − pose‖ <= tolerance (length unit), > 0. Iteration
  // ends as soon as the error is below tolerance / 1000 (or by the rules
  // below). Aiming past the tolerance leaves converged solutions a margin
  // (paper arms: worst 4e-11 tiny, 1e-12 ceres for 1e-9), so recomputing
  // fk in another summation order still passes.
  double tolerance = 1e-9;
  // Stopping rules of the minimiser (of the polish stage when seed_pull >
  // 0), >= 0; raise them only to trade precision for speed. cost = ½‖r‖²
  // over all residuals r.
  //   kTinySolver: |cost_old − cost_new| < function_tolerance · cost_start,
  //                restarted from the cost reached while that halves it
  //   kCeresSolve: |cost_old − cost_new| < function_tolerance · cost_old
  double function_tolerance = 1e-16;
  //   kTinySolver: max_i |(D Jᵀ r)_i| < gradient_tolerance, D the Jacobi
  //                scaling 1 / (1 + ‖column i of J‖) fixed at the start
  //   kCeresSolve: max_i |θ − Π(θ − Jᵀ r)|_i <= gradient_tolerance, Π the
  //                projection onto the bounds
  double gradient_tolerance = 1e-16;
  //   both: ‖Δθ‖ <= parameter_tolerance · (‖θ‖ + parameter_tolerance)
  double parameter_tolerance = 1e-14;
  // Weight w >= 0 of the extra residuals w·(θ − seed), which keep the
  // solution near its seed, so distinct seeds give distinct solutions (the
  // INN's diversity survives refinement). 0 turns them off. They bias the
  // pose error (the minimiser trades it against the distance), so a second
  // stage without them polishes the first stage's result to tolerance: the
  // pull picks where on the solution set to land, the polish lands exactly.
  // The pull stage stops at a relative cost change of 1e-6 (it needs no
  // precision). 0.1 cuts the mean distance from seed to solution by 10–30 %
  // (paper arms, seeds 0.3 rad/joint off a solution) for 1.4–1.9× the time.
  double seed_pull = 0.0;
  // Whether the limits passed to refine() bound θ (see backend). When false
  // the limits are only reported on (RefineSummary::within_limits).
  bool use_limits = true;

  // False, with the reason in *why (when not null), naming the field.
  bool is_valid(std::string* why) const;
};

struct RefineSummary {
  double initial_error = -1;  // ‖fk(seed) − pose‖ (length unit)
  double final_error = -1;    // ‖fk(θ*) − pose‖
  int iterations = -1;        // minimiser iterations, both stages together
  // Converged: final_error <= RefineOptions::tolerance, and within the
  // limits when they are used. (The metrics' "success" is a separate,
  // looser threshold on the same error: eval/solution_metrics.hpp.)
  bool converged = false;
  // θ* within the limits passed (true when none were passed).
  bool within_limits = false;
  RefineBackend backend = RefineBackend::kTinySolver;               // the backend that ran
  RefineTermination termination = RefineTermination::kNotRun;       // the last stage's
  RefineTermination pull_termination = RefineTermination::kNotRun;  // seed_pull > 0
  std::string brief_report() const;
};

// Refines seed (robot.dof() values, rad) towards pose (robot.pose_dim()
// values) and writes θ* to out (dof values; may alias seed). Residual
// fk(θ) − pose with the analytic Jacobian of Robot::evaluate. limits may be
// null (no bounds); otherwise its dof must equal the robot's. With limits in
// use, a seed outside them is first moved onto the nearest bound.
// Throws std::invalid_argument naming the argument on invalid options, null
// pointers, a limits size mismatch, or a non-finite pose or seed. Never
// throws for an unreachable target: it returns converged = false with the
// smallest error found (the arm stretched towards the target). Convergence
// onto the stretched arm is only linear (a large-residual problem: the
// Gauss–Newton model lacks the curvature of the bent-arm directions), so
// 100 iterations may leave it ~1e-5 short of the closest point on a 6-joint
// arm; raise max_iterations (300 reaches 1e-6) when that point matters.
// Thread-safe: no shared state.
RefineSummary refine(const Robot& robot, const JointPrior* limits, const double* pose,
                     const double* seed, double* out, const RefineOptions& options);

// The one rule for "converged" (refinement reached its target): error <=
// options.tolerance, and within the limits when options.use_limits. The
// metrics' "success" (eval/solution_metrics.hpp, kSuccessThreshold) is a
// looser threshold on the same error, chosen for comparing solvers.
bool is_converged(double error, bool within_limits, const RefineOptions& options);

// "tiny" / "ceres".
const char* refine_backend_name(RefineBackend backend);
// Inverse of refine_backend_name; throws std::invalid_argument naming
// "backend" and the accepted names for any other string.
RefineBackend refine_backend_from_name(const std::string& name);

}  // namespace innik
