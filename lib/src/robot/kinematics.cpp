#include "innik/robot/kinematics.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace innik {

void Robot::check_theta(const Eigen::VectorXd& theta, const char* arg) const {
  if (theta.size() != dof()) {
    std::ostringstream msg;
    msg << arg << ": expected " << dof() << " joint angles, got " << theta.size();
    throw std::invalid_argument(msg.str());
  }
}

Eigen::VectorXd Robot::forward(const Eigen::VectorXd& theta) const {
  check_theta(theta, "theta");
  Eigen::VectorXd pose(pose_dim());
  evaluate(theta.data(), pose.data(), nullptr);
  return pose;
}

Eigen::MatrixXd Robot::jacobian(const Eigen::VectorXd& theta) const {
  check_theta(theta, "theta");
  Eigen::VectorXd pose(pose_dim());
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> J(pose_dim(), dof());
  evaluate(theta.data(), pose.data(), J.data());
  return J;
}

RowMatrixXd Robot::forward_batch(const RowMatrixXd& thetas) const {
  if (thetas.cols() != dof()) {
    std::ostringstream msg;
    msg << "thetas: expected " << dof() << " columns, got " << thetas.cols();
    throw std::invalid_argument(msg.str());
  }
  RowMatrixXd poses(thetas.rows(), pose_dim());
  for (Eigen::Index i = 0; i < thetas.rows(); ++i) {
    evaluate(thetas.row(i).data(), poses.row(i).data(), nullptr);
  }
  return poses;
}

void Robot::pose_error(const double* theta, const double* target, double* e,
                       double* J_e_theta) const {
  // error_dim == pose_dim here: e holds the pose, then the difference.
  evaluate(theta, e, J_e_theta);
  for (int i = 0; i < pose_dim(); ++i) e[i] -= target[i];
}

void Robot::pose_features(const double* pose, double* features) const {
  for (int i = 0; i < pose_dim(); ++i) features[i] = pose[i];
}

void Robot::evaluate_features(const double* theta, double* features, double* J) const {
  evaluate(theta, features, J);
}

Eigen::VectorXd Robot::lower_limits() const {
  return Eigen::VectorXd::Constant(dof(), -std::numeric_limits<double>::infinity());
}

Eigen::VectorXd Robot::upper_limits() const {
  return Eigen::VectorXd::Constant(dof(), std::numeric_limits<double>::infinity());
}

PlanarChain::PlanarChain(std::vector<double> link_lengths) : lengths_(std::move(link_lengths)) {
  if (lengths_.size() < 2) {
    throw std::invalid_argument("link_lengths: a planar chain needs at least 2 links, got " +
                                std::to_string(lengths_.size()));
  }
  for (std::size_t i = 0; i < lengths_.size(); ++i) {
    if (!std::isfinite(lengths_[i]) || lengths_[i] <= 0.0) {
      std::ostringstream msg;
      msg << "link_lengths[" << i << "]: must be finite and > 0, got " << lengths_[i];
      throw std::invalid_argument(msg.str());
    }
  }
}

std::string PlanarChain::id() const {
  std::ostringstream out;
  out.precision(17);
  out << "planar[";
  for (std::size_t i = 0; i < lengths_.size(); ++i) {
    out << (i ? "," : "") << lengths_[i];
  }
  out << "]";
  return out.str();
}

void PlanarChain::evaluate(const double* theta, double* pose, double* J) const {
  const int n = dof();
  double angle = 0.0, x = 0.0, y = 0.0;
  // Link i's end point is Σ_{k≤i} l_k (cos φ_k, sin φ_k), φ_k = Σ_{j≤k} θ_j.
  // ∂x/∂θ_j = -Σ_{k≥j} l_k sin φ_k and ∂y/∂θ_j = Σ_{k≥j} l_k cos φ_k: suffix
  // sums, accumulated backwards below.
  double* dx = J;
  double* dy = J ? J + n : nullptr;
  for (int i = 0; i < n; ++i) {
    angle += theta[i];
    const double c = lengths_[i] * std::cos(angle);
    const double s = lengths_[i] * std::sin(angle);
    x += c;
    y += s;
    if (J) {
      dx[i] = -s;
      dy[i] = c;
    }
  }
  pose[0] = x;
  pose[1] = y;
  if (J) {
    for (int i = n - 2; i >= 0; --i) {
      dx[i] += dx[i + 1];
      dy[i] += dy[i + 1];
    }
  }
}

double PlanarChain::reach() const {
  double sum = 0.0;
  for (double l : lengths_) sum += l;
  return sum;
}

PlanarChain paper_arm(int dof) {
  if (dof < 2) {
    throw std::invalid_argument("dof: a planar arm needs at least 2 joints, got " +
                                std::to_string(dof));
  }
  std::vector<double> lengths(dof, 0.5);
  lengths.back() = 1.0;
  return PlanarChain(std::move(lengths));
}

std::unique_ptr<Robot> robot_from_id(const std::string& id) {
  const std::string prefix = "planar[";
  if (id.compare(0, prefix.size(), prefix) == 0 && id.back() == ']') {
    std::vector<double> lengths;
    std::istringstream in(id.substr(prefix.size(), id.size() - prefix.size() - 1));
    std::string item;
    while (std::getline(in, item, ',')) {
      try {
        std::size_t used = 0;
        lengths.push_back(std::stod(item, &used));
        if (used != item.size()) throw std::invalid_argument(item);
      } catch (const std::exception&) {
        throw std::invalid_argument("robot id: bad link length '" + item + "' in '" + id + "'");
      }
    }
    return std::make_unique<PlanarChain>(std::move(lengths));
  }
  if (id.compare(0, 5, "urdf[") == 0) {
    throw std::invalid_argument("robot id: '" + id +
                                "' is a URDF chain; it needs its URDF file (load_urdf, --robot)");
  }
  throw std::invalid_argument("robot id: unknown robot '" + id + "' (expected planar[l1,...,ln])");
}

}  // namespace innik
