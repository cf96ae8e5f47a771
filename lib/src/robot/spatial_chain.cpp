#include "innik/robot/spatial_chain.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace innik {
namespace {

bool finite_rigid(const Eigen::Isometry3d& T) {
  if (!T.matrix().allFinite()) return false;
  const Eigen::Matrix3d R = T.linear();
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-9 && R.determinant() > 0;
}

std::invalid_argument joint_error(std::size_t i, const SpatialJoint& joint,
                                  const std::string& what) {
  std::ostringstream msg;
  msg << "joints[" << i << "] '" << joint.name << "': " << what;
  return std::invalid_argument(msg.str());
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// The full pose's features: position, then R's first two columns.
void write_features(const double* p, const Eigen::Matrix3d& R, double* features) {
  for (int r = 0; r < 3; ++r) {
    features[r] = p[r];
    features[3 + r] = R(r, 0);
    features[6 + r] = R(r, 1);
  }
}

}  // namespace

Eigen::Vector3d so3_log(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double n = q.vec().norm();
  if (n == 0.0) return Eigen::Vector3d::Zero();
  // atan2 keeps the angle accurate both near 0 and near π.
  return (2.0 * std::atan2(n, q.w()) / n) * q.vec();
}

Eigen::Matrix3d so3_right_jacobian_inverse(const Eigen::Vector3d& phi) {
  // Jr⁻¹(φ) = I + ½[φ]× + c(θ)[φ]×², c = 1/θ² − (1 + cos θ)/(2θ sin θ),
  // θ = |φ|. c cancels badly for small θ, where its Taylor series is used.
  const double t2 = phi.squaredNorm(), t = std::sqrt(t2);
  double c;
  if (t < 0.05) {
    c = 1.0 / 12 + t2 * (1.0 / 720 + t2 * (1.0 / 30240 + t2 / 1209600));
  } else {
    c = 1.0 / t2 - (1.0 + std::cos(t)) / (2.0 * t * std::sin(t));
  }
  const Eigen::Matrix3d S = skew(phi);
  return Eigen::Matrix3d::Identity() + 0.5 * S + c * S * S;
}

SpatialChain::SpatialChain(std::vector<SpatialJoint> joints, const Eigen::Isometry3d& tip,
                           PoseTask task, PoseWeights weights, std::string source,
                           std::shared_ptr<const UrdfSource> urdf)
    : joints_(std::move(joints)),
      tip_(tip),
      task_(task),
      weights_(weights),
      source_(std::move(source)),
      urdf_(std::move(urdf)) {
  if (joints_.empty() || static_cast<int>(joints_.size()) > kMaxDof) {
    throw std::invalid_argument("joints: a spatial chain needs 1.." + std::to_string(kMaxDof) +
                                " movable joints, got " + std::to_string(joints_.size()));
  }
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    SpatialJoint& j = joints_[i];
    if (!finite_rigid(j.origin)) throw joint_error(i, j, "origin is not a finite rigid transform");
    const double norm = j.axis.norm();
    if (!std::isfinite(norm) || norm < 1e-12) {
      throw joint_error(i, j, "axis must be finite and non-zero");
    }
    j.axis /= norm;
    if (std::isnan(j.lower) || std::isnan(j.upper)) throw joint_error(i, j, "limit is NaN");
    if (j.lower > j.upper) {
      std::ostringstream msg;
      msg << "lower limit " << j.lower << " is above upper limit " << j.upper;
      throw joint_error(i, j, msg.str());
    }
  }
  if (!finite_rigid(tip_)) throw std::invalid_argument("tip: not a finite rigid transform");
  for (double w : {weights_.position, weights_.rotation}) {
    if (!std::isfinite(w) || w <= 0) {
      throw std::invalid_argument("weights: must be finite and > 0, got " + std::to_string(w));
    }
  }
}

std::string SpatialChain::id() const {
  return source_ + (task_ == PoseTask::kFull ? ":full" : ":position");
}

void SpatialChain::tip_pose(const double* theta, Eigen::Isometry3d* base_T_tip, double* J) const {
  const int n = dof();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const SpatialJoint& joint = joints_[i];
    p += R * joint.origin.translation();
    R = R * joint.origin.linear();
    const Eigen::Vector3d axis = R * joint.axis;
    if (J) {
      // Park the joint's origin and world axis in its column; the columns
      // are finished once the tip position is known.
      for (int r = 0; r < 3; ++r) {
        J[r * n + i] = p[r];
        J[(r + 3) * n + i] = axis[r];
      }
    }
    if (joint.type == SpatialJoint::Type::kRevolute) {
      R = R * Eigen::AngleAxisd(theta[i], joint.axis).toRotationMatrix();
    } else {
      p += theta[i] * axis;
    }
  }
  p += R * tip_.translation();
  R = R * tip_.linear();
  base_T_tip->linear() = R;
  base_T_tip->translation() = p;
  base_T_tip->makeAffine();
  if (!J) return;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d o(J[i], J[n + i], J[2 * n + i]);
    const Eigen::Vector3d a(J[3 * n + i], J[4 * n + i], J[5 * n + i]);
    Eigen::Vector3d linear, angular;
    if (joints_[i].type == SpatialJoint::Type::kRevolute) {
      linear = a.cross(p - o);
      angular = a;
    } else {
      linear = a;
      angular.setZero();
    }
    for (int r = 0; r < 3; ++r) {
      J[r * n + i] = linear[r];
      J[(r + 3) * n + i] = angular[r];
    }
  }
}

Eigen::Isometry3d SpatialChain::tip_pose(const Eigen::VectorXd& theta) const {
  check_theta(theta, "theta");
  Eigen::Isometry3d T;
  tip_pose(theta.data(), &T, nullptr);
  return T;
}

void SpatialChain::evaluate(const double* theta, double* pose, double* J) const {
  const int n = dof();
  double Jg[6 * kMaxDof];
  Eigen::Isometry3d T;
  tip_pose(theta, &T, J ? Jg : nullptr);
  for (int r = 0; r < 3; ++r) pose[r] = T.translation()[r];
  if (J) {
    for (int k = 0; k < 3 * n; ++k) J[k] = Jg[k];
  }
  if (task_ == PoseTask::kPosition) return;
  Eigen::Quaterniond q(T.linear());
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  pose[3] = q.w();
  pose[4] = q.x();
  pose[5] = q.y();
  pose[6] = q.z();
  if (!J) return;
  // q̇ = ½ (0, ω) ⊗ q for the world-frame angular velocity ω:
  // q̇_w = −½ ω·v, q̇_v = ½ (w ω + ω × v).
  const Eigen::Vector3d v = q.vec();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d w(Jg[3 * n + i], Jg[4 * n + i], Jg[5 * n + i]);
    const Eigen::Vector3d dv = 0.5 * (q.w() * w + w.cross(v));
    J[3 * n + i] = -0.5 * w.dot(v);
    J[4 * n + i] = dv.x();
    J[5 * n + i] = dv.y();
    J[6 * n + i] = dv.z();
  }
}

void SpatialChain::pose_features(const double* pose, double* features) const {
  if (task_ == PoseTask::kPosition) {
    for (int r = 0; r < 3; ++r) features[r] = pose[r];
    return;
  }
  write_features(pose, Eigen::Quaterniond(pose[3], pose[4], pose[5], pose[6])
                           .normalized()
                           .toRotationMatrix(),
                 features);
}

void SpatialChain::evaluate_features(const double* theta, double* features, double* J) const {
  if (task_ == PoseTask::kPosition) return evaluate(theta, features, J);
  const int n = dof();
  double Jg[6 * kMaxDof];
  Eigen::Isometry3d T;
  tip_pose(theta, &T, J ? Jg : nullptr);
  const Eigen::Matrix3d& R = T.linear();
  write_features(T.translation().data(), R, features);
  if (!J) return;
  for (int k = 0; k < 3 * n; ++k) J[k] = Jg[k];
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector3d w(Jg[3 * n + j], Jg[4 * n + j], Jg[5 * n + j]);
    for (int c = 0; c < 2; ++c) {
      const Eigen::Vector3d d = w.cross(R.col(c));
      for (int r = 0; r < 3; ++r) J[(3 + 3 * c + r) * n + j] = d[r];
    }
  }
}

void SpatialChain::pose_error(const double* theta, const double* target, double* e,
                              double* J) const {
  const int n = dof();
  double Jg[6 * kMaxDof];
  Eigen::Isometry3d T;
  tip_pose(theta, &T, J ? Jg : nullptr);
  const double wp = weights_.position, wr = weights_.rotation;
  for (int r = 0; r < 3; ++r) e[r] = wp * (T.translation()[r] - target[r]);
  if (J) {
    for (int k = 0; k < 3 * n; ++k) J[k] = wp * Jg[k];
  }
  if (task_ == PoseTask::kPosition) return;
  const Eigen::Quaterniond q_target =
      Eigen::Quaterniond(target[3], target[4], target[5], target[6]).normalized();
  const Eigen::Matrix3d R = T.linear();
  // E = R*ᵀR turns with body rate Rᵀω, and φ = log E moves as
  // φ̇ = Jr⁻¹(φ) Rᵀ ω.
  const Eigen::Vector3d phi = so3_log(q_target.toRotationMatrix().transpose() * R);
  for (int r = 0; r < 3; ++r) e[3 + r] = wr * phi[r];
  if (!J) return;
  const Eigen::Matrix3d M = wr * so3_right_jacobian_inverse(phi) * R.transpose();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d w(Jg[3 * n + i], Jg[4 * n + i], Jg[5 * n + i]);
    const Eigen::Vector3d d = M * w;
    for (int r = 0; r < 3; ++r) J[(3 + r) * n + i] = d[r];
  }
}

Eigen::VectorXd SpatialChain::lower_limits() const {
  Eigen::VectorXd v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joints_[i].lower;
  return v;
}

Eigen::VectorXd SpatialChain::upper_limits() const {
  Eigen::VectorXd v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joints_[i].upper;
  return v;
}

double SpatialChain::reach() const {
  double sum = tip_.translation().norm();
  for (const SpatialJoint& j : joints_) {
    sum += j.origin.translation().norm();
    if (j.type == SpatialJoint::Type::kPrismatic) {
      sum += std::max(std::abs(j.lower), std::abs(j.upper));
    }
  }
  return sum;
}

void SpatialChain::joint_origins(const double* theta, Eigen::Matrix3Xd* points) const {
  const int n = dof();
  points->resize(3, n + 2);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  points->col(0) = p;
  for (int i = 0; i < n; ++i) {
    const SpatialJoint& joint = joints_[i];
    p += R * joint.origin.translation();
    R = R * joint.origin.linear();
    points->col(i + 1) = p;
    if (joint.type == SpatialJoint::Type::kRevolute) {
      R = R * Eigen::AngleAxisd(theta[i], joint.axis).toRotationMatrix();
    } else {
      p += theta[i] * (R * joint.axis);
    }
  }
  points->col(n + 1) = p + R * tip_.translation();
}

}  // namespace innik
