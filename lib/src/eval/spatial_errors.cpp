#include "innik/eval/spatial_errors.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "innik/core/quantile.hpp"
#include "innik/eval/seed_samples.hpp"

namespace innik {
namespace {

// Mean, median and 95th percentile (nearest rank) of v (not empty).
ErrorSummary summarize(std::vector<double> v) {
  ErrorSummary s;
  double sum = 0;
  for (const double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  s.median = quantile(v, 0.5);
  s.p95 = quantile(std::move(v), 0.95);
  return s;
}

}  // namespace

SpatialErrorStats spatial_error_stats(const Robot& robot, const RowMatrixXd& thetas,
                                      const RowMatrixXd& targets, const JointPrior* limits) {
  const int m = robot.pose_dim(), n = robot.dof();
  if (m != 7 && m != 3) {
    throw std::invalid_argument("robot: " + robot.id() + " has a " + std::to_string(m) +
                                "-number pose; spatial errors need 7 (full pose) or 3 (position)");
  }
  if (thetas.cols() != n || targets.cols() != m || thetas.rows() != targets.rows()) {
    throw std::invalid_argument(
        std::string(thetas.cols() != n ? "thetas" : "targets") + ": expected N x " +
        std::to_string(n) + " joints and N x " + std::to_string(m) + " targets, got " +
        std::to_string(thetas.rows()) + " x " + std::to_string(thetas.cols()) + " and " +
        std::to_string(targets.rows()) + " x " + std::to_string(targets.cols()));
  }
  SpatialErrorStats s;
  s.count = thetas.rows();
  if (s.count == 0) return s;
  std::vector<double> position, rotation;
  std::int64_t within = 0;
  Eigen::VectorXd pose(m);
  for (Eigen::Index i = 0; i < thetas.rows(); ++i) {
    robot.evaluate(thetas.row(i).data(), pose.data(), nullptr);
    position.push_back((pose.head<3>() - targets.row(i).head<3>().transpose()).norm());
    if (m == 7) {
      // q and −q are one rotation: the angle between them is 2·acos|q·q*|.
      const Eigen::Vector4d q = pose.tail<4>().normalized();
      const Eigen::Vector4d q_target = targets.row(i).tail<4>().transpose().normalized();
      rotation.push_back(2.0 * std::acos(std::min(1.0, std::abs(q.dot(q_target)))));
    }
    within += !limits || limits->within_limits(thetas.row(i).data());
  }
  s.position = summarize(std::move(position));
  if (m == 7) s.rotation = summarize(std::move(rotation));
  s.within_limits = static_cast<double>(within) / static_cast<double>(s.count);
  return s;
}

SpatialErrorStats spatial_seed_errors(const IkSolver& solver, const RowMatrixXd& poses, int k) {
  const IkModel& model = solver.model();
  const JointPrior* limits = model.prior().has_limits() ? &model.prior() : nullptr;
  return spatial_error_stats(model.robot(), unrefined_seeds(solver, poses, k),
                             repeat_rows(poses, k), limits);
}

}  // namespace innik
