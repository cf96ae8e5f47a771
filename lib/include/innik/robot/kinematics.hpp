// Robot kinematics: the interface every solver and the INN's training data
// stand on, and the planar serial chain of the paper (Sec. 4, "Datasets").
//
// Joint angles are in rad, lengths and positions in the robot's length unit
// (the paper's arms: "units"); all kinematics is in double.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "innik/core/matrix.hpp"

namespace innik {

// A serial robot seen from its end effector: θ (dof) -> pose (pose_dim).
// Implementations are immutable after construction and safe to share between
// threads.
class Robot {
 public:
  virtual ~Robot() = default;

  // Number of joints n.
  virtual int dof() const = 0;
  // Size m of the pose vector the robot's IK targets (2 for a planar arm).
  virtual int pose_dim() const = 0;
  // A short identifier of the robot's kind and shape, e.g.
  // "planar[0.5,0.5,0.5,1]": two robots with equal ids have equal kinematics.
  virtual std::string id() const = 0;

  // The hot-path primitive: pose (pose_dim) of joint vector theta (dof), and
  // optionally the Jacobian d pose / d theta, row-major pose_dim × dof.
  // Pointers must not alias; J_pose_theta may be null. Never allocates.
  virtual void evaluate(const double* theta, double* pose, double* J_pose_theta) const = 0;

  // Convenience forms; they check sizes and throw std::invalid_argument
  // naming the argument.
  Eigen::VectorXd forward(const Eigen::VectorXd& theta) const;
  Eigen::MatrixXd jacobian(const Eigen::VectorXd& theta) const;
  // Poses of a batch: thetas is B×dof, result B×pose_dim; row i of the
  // result equals forward(thetas.row(i)) bit for bit.
  RowMatrixXd forward_batch(const RowMatrixXd& thetas) const;

  // Largest distance from the base the end effector can reach (for reach
  // checks and error messages).
  virtual double reach() const = 0;

  // Size of the pose error the solvers minimise: pose_dim() for planar arms,
  // 6 for a full spatial pose, 3 for position-only.
  virtual int error_dim() const { return pose_dim(); }
  // e(θ; target) (error_dim values) and optionally J = de/dθ (row-major
  // error_dim × dof; may be null). target has pose_dim values. Default:
  // evaluate(θ) − target. SpatialChain:
  // [p − p*; log(R*ᵀR)] (m, rad), each part scaled by the chain's weights.
  // Pointers must not alias. Never allocates; thread-safe.
  virtual void pose_error(const double* theta, const double* target, double* e,
                          double* J_e_theta) const;
  // A continuous description of a pose for learning and nearest-neighbour
  // lookup: pose_feature_dim() values from pose (pose_dim values). Default:
  // the pose itself. SpatialChain, full pose: position and the first two
  // columns of R (9 values), which, unlike the quaternion kept at qw >= 0,
  // do not jump where qw crosses 0 (the 6-D rotation representation of
  // Zhou et al. 2019, which IKFlow conditions on). Never allocates.
  virtual int pose_feature_dim() const { return pose_dim(); }
  virtual void pose_features(const double* pose, double* features) const;
  // The features of θ's pose and optionally their Jacobian (row-major
  // pose_feature_dim × dof; may be null): what an ex-post network learns to
  // output (robot/feature_view.hpp). Default: evaluate(), the features being
  // the pose. Never allocates; thread-safe.
  virtual void evaluate_features(const double* theta, double* features,
                                 double* J_features_theta) const;

  // Joint limits (dof values each, rad or m; ±infinity where unbounded).
  // Default: unbounded.
  virtual Eigen::VectorXd lower_limits() const;
  virtual Eigen::VectorXd upper_limits() const;

 protected:
  void check_theta(const Eigen::VectorXd& theta, const char* arg) const;
};

// Planar serial chain with revolute joints, end-effector position only:
//   x = Σ_i l_i cos(Σ_{j≤i} θ_j),   y = Σ_i l_i sin(Σ_{j≤i} θ_j).
class PlanarChain final : public Robot {
 public:
  // At least 2 links, each length finite and > 0; otherwise throws
  // std::invalid_argument naming "link_lengths".
  explicit PlanarChain(std::vector<double> link_lengths);

  int dof() const override { return static_cast<int>(lengths_.size()); }
  int pose_dim() const override { return 2; }
  std::string id() const override;
  void evaluate(const double* theta, double* pose, double* J_pose_theta) const override;
  double reach() const override;

  const std::vector<double>& link_lengths() const { return lengths_; }

 private:
  std::vector<double> lengths_;
};

// The paper's arms: n joints (4, 5 or 6 in the paper; any n >= 2 accepted),
// every link 0.5 long except the last, 1.0.
PlanarChain paper_arm(int dof);

// Rebuilds a robot from its id() string; throws std::invalid_argument when
// the id is not one innik knows. Spatial chains ("urdf[...]") cannot be
// rebuilt from their id alone (it holds the URDF's hash, not its content):
// their ids are refused here with a message saying the URDF is needed.
std::unique_ptr<Robot> robot_from_id(const std::string& id);

}  // namespace innik
