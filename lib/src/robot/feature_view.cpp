#include "innik/robot/feature_view.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace innik {

int expost_width(const Robot& robot) {
  return std::max(robot.dof(), robot.pose_feature_dim() + robot.dof() - robot.error_dim());
}

bool expost_width_fits(const Robot& robot, int width) {
  return width >= robot.dof() && width - robot.pose_feature_dim() >= 1;
}

PaddedFeatureView::PaddedFeatureView(std::shared_ptr<const Robot> robot, int width)
    : robot_(std::move(robot)), width_(width) {
  if (!robot_) throw std::invalid_argument("robot: must not be null");
  if (!expost_width_fits(*robot_, width_)) {
    throw std::invalid_argument("width: " + std::to_string(width_) + " for " +
                                std::to_string(robot_->dof()) + " joints and " +
                                std::to_string(robot_->pose_feature_dim()) +
                                " pose features; needs >= the joints and > the features");
  }
}

std::string PaddedFeatureView::id() const {
  return "features[" + std::to_string(width_) + "](" + robot_->id() + ")";
}

void PaddedFeatureView::evaluate(const double* theta, double* features, double* J) const {
  const int n = robot_->dof(), m = robot_->pose_feature_dim();
  if (!J) return robot_->evaluate_features(theta, features, nullptr);
  // The robot's m × n Jacobian fills the first n columns of each row.
  robot_->evaluate_features(theta, features, J);
  for (int r = m - 1; r >= 0; --r) {
    for (int j = width_ - 1; j >= n; --j) J[r * width_ + j] = 0.0;
    for (int j = n - 1; j >= 0; --j) J[r * width_ + j] = J[r * n + j];
  }
}

}  // namespace innik
