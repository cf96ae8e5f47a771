// A serial chain in 3-D space (revolute and prismatic joints), usually read
// from a URDF by load_urdf (robot/urdf.hpp).
//
// Frames: the base frame is the base link's frame; joint i's frame at θ_i = 0
// is origin_i in the frame of joint i−1 after its motion (joint 0: the base),
// exactly as a URDF joint's <origin> places it in its parent link (fixed
// joints are folded into the next origin, or into the tip transform). Lengths
// in m, angles in rad.
//
// Pose vector (pose_dim): kFull: [x, y, z, qw, qx, qy, qz], the tip's
// position and unit quaternion (w first) in the base frame, with the sign
// chosen so that qw >= 0 (q and −q are the same rotation); kPosition:
// [x, y, z]. evaluate()'s Jacobian is the exact derivative of that vector
// (7×n or 3×n); solvers use pose_error() instead, whose Jacobian is exact and
// free of the quaternion's sign flip. geometric_jacobian() gives the usual
// 6×n [linear; angular] Jacobian (base frame, reference point at the tip).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "innik/robot/kinematics.hpp"

namespace innik {

// What the IK targets: the full 6-D pose or the tip's position only (3-D,
// more redundancy).
enum class PoseTask { kFull, kPosition };

// Scales of the two parts of the pose error (dimensionless, > 0, finite):
// e = [position · (p − p*); rotation · log(R*ᵀR)].
struct PoseWeights {
  double position = 1.0;
  double rotation = 1.0;
};

struct UrdfSource;  // robot/urdf.hpp: the text and options a chain was parsed from

struct SpatialJoint {
  enum class Type { kRevolute, kPrismatic };
  std::string name;
  Type type = Type::kRevolute;
  // Previous joint's moving frame (or the base) → this joint's frame at 0.
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  // Unit axis of rotation or translation, in this joint's frame.
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  // Limits (rad or m); ±infinity for a continuous joint.
  double lower = -1.0, upper = 1.0;
};

class SpatialChain final : public Robot {
 public:
  // At most this many joints (evaluate keeps its scratch on the stack).
  static constexpr int kMaxDof = 64;

  // joints: 1..kMaxDof movable joints; tip: last joint's moving frame → tip
  // frame. source names where the chain came from and forms id() (e.g.
  // "urdf[<hash>,<base>,<tip>]"; id() appends the task). Throws
  // std::invalid_argument naming the joint when an axis is zero or not
  // finite (others are normalised), an origin is not finite or not rigid,
  // limits are NaN or lower > upper, and when the weights are not finite
  // and > 0. urdf: what parse_urdf built the chain from (null for a chain
  // built in code), kept so that a model file can carry its robot.
  SpatialChain(std::vector<SpatialJoint> joints, const Eigen::Isometry3d& tip, PoseTask task,
               PoseWeights weights, std::string source,
               std::shared_ptr<const UrdfSource> urdf = nullptr);

  int dof() const override { return static_cast<int>(joints_.size()); }
  int pose_dim() const override { return task_ == PoseTask::kFull ? 7 : 3; }
  int error_dim() const override { return task_ == PoseTask::kFull ? 6 : 3; }
  int pose_feature_dim() const override { return task_ == PoseTask::kFull ? 9 : 3; }
  void pose_features(const double* pose, double* features) const override;
  // kFull: dp/dθ and, for the rotation columns c of R, dc/dθ_j = ω_j × c
  // (ω_j the geometric Jacobian's angular column).
  void evaluate_features(const double* theta, double* features, double* J) const override;
  // source with the task: "urdf[<hash>,<base>,<tip>]:full" or ":position".
  std::string id() const override;
  void evaluate(const double* theta, double* pose, double* J_pose_theta) const override;
  // kFull: e = [w_p (p − p*); w_r log(R*ᵀR)], target [x,y,z,qw,qx,qy,qz]
  // (the quaternion is normalised here, so it must not be zero). kPosition:
  // e = w_p (p − p*). J = de/dθ uses the inverse right Jacobian of SO(3), so
  // it is exact except at rotation errors of π, where log is not smooth.
  void pose_error(const double* theta, const double* target, double* e,
                  double* J_e_theta) const override;
  Eigen::VectorXd lower_limits() const override;
  Eigen::VectorXd upper_limits() const override;
  // Sum of the link offsets and prismatic travel (∞ for unbounded travel).
  double reach() const override;

  // Tip pose in the base frame; with J (row-major 6×dof, may be null) the
  // geometric Jacobian [dp/dθ; ω/θ̇] in the base frame. Never allocates.
  void tip_pose(const double* theta, Eigen::Isometry3d* base_T_tip, double* J) const;
  Eigen::Isometry3d tip_pose(const Eigen::VectorXd& theta) const;
  // The links as a polyline: columns are the base origin, each joint frame's
  // origin (joints 1..n) and the tip, in the base frame (n + 2 columns).
  void joint_origins(const double* theta, Eigen::Matrix3Xd* points) const;

  const std::vector<SpatialJoint>& joints() const { return joints_; }
  const Eigen::Isometry3d& tip_transform() const { return tip_; }
  PoseTask task() const { return task_; }
  const PoseWeights& weights() const { return weights_; }
  const std::string& source() const { return source_; }
  // The URDF text and options that rebuild this chain (parse_urdf), or null.
  const UrdfSource* urdf() const { return urdf_.get(); }

 private:
  std::vector<SpatialJoint> joints_;
  Eigen::Isometry3d tip_;
  PoseTask task_;
  PoseWeights weights_;
  std::string source_;
  std::shared_ptr<const UrdfSource> urdf_;
};

// The rotation vector φ = log(R) (|φ| <= π) and the inverse right Jacobian
// Jr⁻¹(φ), which maps a body-frame angular velocity of R to φ̇. Exposed for
// tests and solvers; neither allocates.
Eigen::Vector3d so3_log(const Eigen::Matrix3d& R);
Eigen::Matrix3d so3_right_jacobian_inverse(const Eigen::Vector3d& phi);

}  // namespace innik
