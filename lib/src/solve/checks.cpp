#include "solve/checks.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "innik/robot/pose_target.hpp"
#include "innik/robot/spatial_chain.hpp"

namespace innik::detail {

void check_pose(const Eigen::VectorXd& pose, Eigen::Index pose_dim, const char* arg) {
  if (pose.size() != pose_dim) {
    throw std::invalid_argument(std::string(arg) + ": expected " + std::to_string(pose_dim) +
                                " values, got " + std::to_string(pose.size()));
  }
  for (Eigen::Index i = 0; i < pose_dim; ++i) {
    if (!std::isfinite(pose[i])) {
      std::ostringstream msg;
      msg << arg << "[" << i << "]: must be finite, got " << pose[i];
      throw std::invalid_argument(msg.str());
    }
    // As pose_target.hpp bounds a spatial target: farther is a unit
    // mistake, and the float network would overflow on it (1e39 gave NaN).
    if (std::abs(pose[i]) > kMaxTargetPosition) {
      std::ostringstream msg;
      msg << arg << "[" << i << "]: must be within +-" << kMaxTargetPosition << ", got " << pose[i];
      throw std::invalid_argument(msg.str());
    }
  }
}

Eigen::VectorXd checked_target(const Robot& robot, const Eigen::VectorXd& pose, const char* arg) {
  check_pose(pose, robot.pose_dim(), arg);
  if (dynamic_cast<const SpatialChain*>(&robot)) return pose_target(pose, arg).values;
  return pose;
}

void check_k(std::int64_t k, std::int64_t max_k, const char* why_max) {
  if (k < 1 || k > max_k) {
    std::string msg = "k: must be in [1, " + std::to_string(max_k) + "]";
    if (why_max) msg += std::string(" (") + why_max + ")";
    throw std::invalid_argument(msg + ", got " + std::to_string(k));
  }
}

}  // namespace innik::detail
