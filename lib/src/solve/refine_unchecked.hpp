// The refinement the solvers run per seed, without refine()'s argument
// checks (private to the library): IkSolver and the baselines validate their
// options when they are built and the pose once per call, so the k seeds of
// one call skip the checks (about 150 ns against 2.25 µs per refinement).
#pragma once

#include "innik/solve/refine.hpp"

namespace innik::detail {

// refine() without its checks. Preconditions: options.is_valid(), non-null
// pointers, limits (if any) sized for the robot, a finite pose. A non-finite
// seed is not a precondition: it comes back as termination kFailure, not
// converged, with the seed as the solution.
RefineSummary refine_unchecked(const Robot& robot, const JointPrior* limits, const double* pose,
                               const double* seed, double* out, const RefineOptions& options);

// ‖fk(theta) − pose‖, the error every planar solution reports.
double pose_error_norm(const Robot& robot, const double* theta, const double* pose);

}  // namespace innik::detail
