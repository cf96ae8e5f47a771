#include "innik/robot/pose_target.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace innik {

PoseTarget pose_target(const Eigen::VectorXd& values, const std::string& arg) {
  if (values.size() != 3 && values.size() != 7) {
    throw std::invalid_argument(arg + ": expected 3 values (x,y,z) or 7 (x,y,z,qw,qx,qy,qz), got " +
                                std::to_string(values.size()));
  }
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      std::ostringstream msg;
      msg << arg << "[" << i << "]: must be finite, got " << values[i];
      throw std::invalid_argument(msg.str());
    }
  }
  for (Eigen::Index i = 0; i < 3; ++i) {
    if (!(std::abs(values[i]) <= kMaxTargetPosition)) {
      std::ostringstream msg;
      msg << arg << "[" << i << "]: position " << values[i] << " is beyond +-" << kMaxTargetPosition
          << " m";
      throw std::invalid_argument(msg.str());
    }
  }
  PoseTarget out;
  out.values = values;
  if (values.size() == 3) {
    out.task = PoseTask::kPosition;
    return out;
  }
  const double norm = values.tail(4).norm();
  if (!(std::abs(norm - 1.0) <= kQuaternionNormTolerance)) {
    std::ostringstream msg;
    msg << arg << ": quaternion (qw,qx,qy,qz) has norm " << norm << "; it must be within "
        << kQuaternionNormTolerance << " of 1";
    throw std::invalid_argument(msg.str());
  }
  // A quaternion unit to rounding keeps its bits (only the sign may flip):
  // dividing by a norm one ulp off 1 would move them, and with them the
  // target's random streams (pose_hash), differently on each compiler.
  const double scale =
      std::abs(norm - 1.0) <= 4 * std::numeric_limits<double>::epsilon() ? 1.0 : norm;
  out.values.tail(4) /= (values[3] < 0 ? -scale : scale);
  return out;
}

PoseTarget parse_pose_target(const std::string& text, const std::string& arg) {
  std::vector<double> numbers;
  std::istringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      numbers.push_back(std::stod(item, &used));
      while (used < item.size() && item[used] == ' ') ++used;
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw std::invalid_argument(arg + ": '" + item + "' is not a number (in '" + text + "')");
    }
  }
  if (!text.empty() && text.back() == ',') {
    throw std::invalid_argument(arg + ": trailing comma in '" + text + "'");
  }
  return pose_target(Eigen::Map<const Eigen::VectorXd>(numbers.data(), numbers.size()), arg);
}

PoseTarget pose_target(const Eigen::Isometry3d& T, const std::string& arg) {
  const Eigen::Matrix3d R = T.linear();
  if (!T.matrix().allFinite() || (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-9 ||
      R.determinant() < 0) {
    throw std::invalid_argument(arg + ": not a finite rigid transform");
  }
  const Eigen::Quaterniond q(R);
  Eigen::VectorXd values(7);
  values << T.translation(), q.w(), q.x(), q.y(), q.z();
  return pose_target(values, arg);
}

}  // namespace innik
