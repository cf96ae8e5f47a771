// A box-constrained Levenberg–Marquardt on Eigen: the fast refinement path
// that respects joint limits (ceres::TinySolver has no bounds; ceres::Solve
// has them but costs a Problem per call).
//
// Projected LM with an active set: joints sitting on a bound whose gradient
// pushes them outward are frozen for the step, the damped Gauss–Newton step
// is solved over the free joints, and the trial point is projected back onto
// the box. The gain ratio uses the model at the projected step, so the
// acceptance test stays honest when the projection cuts the step.
#pragma once

#include "innik/solve/termination.hpp"

#include <string>

namespace innik {

// min ½‖r(θ)‖² over lower <= θ <= upper. r has num_residuals() values,
// its Jacobian is row-major num_residuals() × num_parameters().
class LeastSquares {
 public:
  virtual ~LeastSquares() = default;
  virtual int num_residuals() const = 0;
  virtual int num_parameters() const = 0;
  virtual void evaluate(const double* theta, double* r, double* J_row_major) const = 0;
};

struct BoundedLmOptions {
  int max_iterations = 100;  // accepted and rejected steps both count
  // Stop once ½‖r‖² < cost_threshold (0: never on cost).
  double cost_threshold = 0.0;
  // Stop when an accepted step lowers the cost by less than
  // function_tolerance · cost.
  double function_tolerance = 1e-16;
  // Stop when max_i |θ − Π(θ − Jᵀr)|_i <= gradient_tolerance (Π the
  // projection onto the box): a stationary point of the bounded problem.
  double gradient_tolerance = 1e-16;
  // Stop when ‖Δθ‖ <= parameter_tolerance · (‖θ‖ + parameter_tolerance).
  double parameter_tolerance = 1e-14;
};

struct BoundedLmResult {
  int iterations = 0;
  RefineTermination termination = RefineTermination::kNotRun;
};

// Largest problem handled (on the stack; larger sizes throw
// std::invalid_argument naming "problem").
constexpr int kBoundedLmMaxResiduals = 96;
constexpr int kBoundedLmMaxParameters = 64;

// Minimises in place on theta (num_parameters values), which is first
// clamped into the box. lower/upper may hold ±inf; either may be null (no
// bound on that side). Allocation-free.
BoundedLmResult bounded_lm(const LeastSquares& problem, const double* lower, const double* upper,
                           const BoundedLmOptions& options, double* theta);

}  // namespace innik
