// Errors of joint vectors against spatial targets, as IKFlow reports its
// samples: the tip's position error (the robot's length unit: m for URDF
// chains) and rotation error (the angle of R*ᵀR, rad), each as mean, median
// and 95th percentile, with the share of joint vectors within the limits.
// The seeds of a learned model are measured unrefined: refinement then
// decides success (docs/spatial.md, docs/conditional.md).
#pragma once

#include <cstdint>

#include "innik/core/matrix.hpp"
#include "innik/robot/kinematics.hpp"
#include "innik/robot/prior.hpp"
#include "innik/solve/solver.hpp"

namespace innik {

struct ErrorSummary {
  double mean = -1, median = -1, p95 = -1;
};

struct SpatialErrorStats {
  std::int64_t count = 0;     // joint vectors measured
  ErrorSummary position;      // ‖p − p*‖
  ErrorSummary rotation;      // angle of R*ᵀR; all -1 for a position-only task
  double within_limits = -1;  // fraction of joint vectors within the limits
};

// Errors of thetas (N × dof) against targets (N × pose_dim) of a spatial
// robot: pose_dim 7 ([x, y, z, qw, qx, qy, qz], full pose) or 3 (position
// only). limits: the joint limits to check (null: every vector counts as
// within). Throws std::invalid_argument naming "robot" (another pose size),
// "thetas" or "targets" (sizes that do not match).
SpatialErrorStats spatial_error_stats(const Robot& robot, const RowMatrixXd& thetas,
                                      const RowMatrixXd& targets,
                                      const JointPrior* limits = nullptr);

// The solver's unrefined seeds, k per pose (its options' refine_seeds is
// ignored), against the model's prior limits.
SpatialErrorStats spatial_seed_errors(const IkSolver& solver, const RowMatrixXd& poses, int k);

}  // namespace innik
