#include "innik/robot/ik_error.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "innik/core/quantile.hpp"

namespace innik {
IkErrorStats ik_error_stats(const Robot& robot, const RowMatrixXd& thetas,
                            const RowMatrixXd& targets) {
  const int m = robot.pose_dim();
  if (thetas.cols() != robot.dof() || targets.cols() != m || thetas.rows() != targets.rows()) {
    throw std::invalid_argument("thetas/targets: expected N×dof and N×pose_dim");
  }
  IkErrorStats s;
  s.count = thetas.rows();
  std::vector<double> err(s.count);
  Eigen::VectorXd sq = Eigen::VectorXd::Zero(m);
  std::vector<double> pose(m);
  for (Eigen::Index i = 0; i < s.count; ++i) {
    robot.evaluate(thetas.row(i).data(), pose.data(), nullptr);
    double e2 = 0;
    for (int c = 0; c < m; ++c) {
      const double d = pose[c] - targets(i, c);
      sq[c] += d * d;
      e2 += d * d;
    }
    err[i] = std::sqrt(e2);
  }
  if (s.count == 0) return s;
  s.rmse_per_coordinate = (sq / double(s.count)).cwiseSqrt();
  s.rmse = std::sqrt(sq.sum() / double(s.count));
  s.rmse_coordinate = s.rmse / std::sqrt(double(m));
  s.max = *std::max_element(err.begin(), err.end());
  s.median = err.empty() ? -1 : quantile(err, 0.5);
  s.p95 = err.empty() ? -1 : quantile(std::move(err), 0.95);
  return s;
}

void split_pose_error(const Robot& robot, const double* theta, const double* target,
                      double* position, double* rotation) {
  Eigen::VectorXd e(robot.error_dim());
  robot.pose_error(theta, target, e.data(), nullptr);
  const int np = std::min<int>(3, static_cast<int>(e.size()));
  *position = e.head(np).norm();
  *rotation = e.size() > 3 ? e.tail(e.size() - 3).norm() : 0.0;
}

}  // namespace innik
