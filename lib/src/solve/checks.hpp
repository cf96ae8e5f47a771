// The argument checks every solver runs once per call at its public
// boundary (private to the library): one wording for every solver, one
// kMaxSolutions (solutions.hpp).
#pragma once

#include <cstdint>

#include <Eigen/Core>

namespace innik::detail {

// Throws std::invalid_argument naming "pose" unless it holds pose_dim finite
// values.
void check_pose(const Eigen::VectorXd& pose, Eigen::Index pose_dim);
// Throws std::invalid_argument naming "k" unless 1 <= k <= max_k; why_max
// says where max_k comes from when it is not kMaxSolutions (null: it is).
void check_k(std::int64_t k, std::int64_t max_k, const char* why_max = nullptr);

}  // namespace innik::detail
