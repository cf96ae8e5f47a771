// IK targets for spatial chains: [x, y, z, qw, qx, qy, qz] (m; unit
// quaternion, w first) for the full pose, or [x, y, z] for position-only IK.
// One place checks and normalises them, for the library and the CLI's
// --pose alike.
#pragma once

#include <string>

#include <Eigen/Geometry>

#include "innik/robot/spatial_chain.hpp"

namespace innik {

struct PoseTarget {
  PoseTask task = PoseTask::kFull;
  // 7 values (kFull: unit quaternion with qw >= 0) or 3 (kPosition); what
  // SpatialChain::pose_error takes as its target.
  Eigen::VectorXd values;
};

// Largest |‖q‖ − 1| accepted (and normalised away); farther is refused as a
// likely typo.
inline constexpr double kQuaternionNormTolerance = 1e-3;

// Largest |x|, |y|, |z| of a target (m): no arm reaches that far, and
// squared errors of farther ones overflow (1e154 gave an error of inf,
// printed as null).
inline constexpr double kMaxTargetPosition = 1e6;

// values: 3 or 7 numbers, all finite, the position within
// kMaxTargetPosition. The quaternion is normalised when its
// norm is within kQuaternionNormTolerance of 1 and flipped to qw >= 0.
// Throws std::invalid_argument naming `arg` otherwise.
PoseTarget pose_target(const Eigen::VectorXd& values, const std::string& arg = "pose");
// The same from text "x,y,z[,qw,qx,qy,qz]" (commas, optional spaces).
PoseTarget parse_pose_target(const std::string& text, const std::string& arg = "--pose");
// A full-pose target from a transform; throws when it is not finite and
// rigid (its rotation orthonormal to 1e-9).
PoseTarget pose_target(const Eigen::Isometry3d& base_T_tip, const std::string& arg = "pose");

}  // namespace innik
