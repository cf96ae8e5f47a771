#include "innik/data/feature_dataset.hpp"

#include <stdexcept>
#include <string>

namespace innik {

Dataset feature_dataset(const PaddedFeatureView& view, const Dataset& set) {
  const Robot& robot = view.robot();
  const int n = robot.dof(), m = robot.pose_dim();
  if (set.theta.cols() != n || set.pose.cols() != m || set.pose.rows() != set.theta.rows()) {
    throw std::invalid_argument("set: " + std::to_string(set.theta.cols()) + " joints and " +
                                std::to_string(set.pose.cols()) + " pose values, expected " +
                                std::to_string(n) + " and " + std::to_string(m) + " of " +
                                robot.id());
  }
  Dataset out;
  out.theta = RowMatrixXd::Zero(set.size(), view.dof());
  out.theta.leftCols(n) = set.theta;
  out.pose.resize(set.size(), view.pose_dim());
  for (Eigen::Index i = 0; i < set.size(); ++i) {
    robot.pose_features(set.pose.row(i).data(), out.pose.row(i).data());
  }
  return out;
}

DataSplits feature_splits(const PaddedFeatureView& view, const DataSplits& splits) {
  DataSplits out = splits;
  out.train = feature_dataset(view, splits.train);
  out.validation = feature_dataset(view, splits.validation);
  out.test = feature_dataset(view, splits.test);
  out.robot_id = view.id();
  return out;
}

}  // namespace innik
