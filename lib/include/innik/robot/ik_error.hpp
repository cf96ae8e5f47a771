// Errors of joint vectors against their target poses under a robot's
// kinematics: the statistics every RMSE figure of innik is computed with.
//
// RMSE is Euclidean, sqrt(mean ‖fk(θ̂) − x‖²) over all rows; the
// per-coordinate figure, Euclidean/√m, is reported beside it (the paper's
// INN 1 column matches that definition: docs/method.md).
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "innik/core/matrix.hpp"
#include "innik/robot/kinematics.hpp"

namespace innik {

struct IkErrorStats {
  std::int64_t count = 0;                  // poses × samples evaluated
  double rmse = -1;                        // Euclidean
  double rmse_coordinate = -1;             // Euclidean / √m (per coordinate)
  Eigen::VectorXd rmse_per_coordinate;     // one per pose coordinate
  double median = -1, p95 = -1, max = -1;  // of the Euclidean error
};

// Errors of joint vectors thetas (N×n) against targets (N×m).
IkErrorStats ik_error_stats(const Robot& robot, const RowMatrixXd& thetas,
                            const RowMatrixXd& targets);

// Position and rotation parts of the pose error of theta at target
// (Robot::pose_error): the first three error values (the length unit; both
// values of a planar arm) and the rest (rad; 0 for position-only and planar
// tasks), each as a Euclidean norm.
void split_pose_error(const Robot& robot, const double* theta, const double* target,
                      double* position, double* rotation);

}  // namespace innik
