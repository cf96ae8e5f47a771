// The argument checks every solver runs once per call at its public
// boundary (private to the library): one wording for every solver, one
// kMaxSolutions (solutions.hpp).
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "innik/robot/kinematics.hpp"

namespace innik::detail {

// Throws std::invalid_argument naming `arg` unless it holds pose_dim finite
// values within ±kMaxTargetPosition.
void check_pose(const Eigen::VectorXd& pose, Eigen::Index pose_dim, const char* arg = "pose");
// check_pose, then for a spatial chain pose_target's rules (pose_target.hpp:
// the quaternion of a full pose normalised, or refused far from unit norm):
// the target every restart-loop solve runs on.
Eigen::VectorXd checked_target(const Robot& robot, const Eigen::VectorXd& pose,
                               const char* arg = "pose");
// Throws std::invalid_argument naming "k" unless 1 <= k <= max_k; why_max
// says where max_k comes from when it is not kMaxSolutions (null: it is).
void check_k(std::int64_t k, std::int64_t max_k, const char* why_max = nullptr);

}  // namespace innik::detail
