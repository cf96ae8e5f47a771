#include "innik/eval/spatial_errors.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "expect_invalid.hpp"
#include "innik/robot/urdf.hpp"
#include "shipped_robot.hpp"

namespace innik {
namespace {

std::shared_ptr<const SpatialChain> panda(PoseTask task = PoseTask::kFull) {
  return innik::testing::shipped_robot("panda", task);
}

Eigen::VectorXd theta0() {
  Eigen::VectorXd t(7);
  t << 0.2, -0.4, 0.3, -1.9, 0.1, 1.6, -0.5;
  return t;
}

// Target i is the tip of theta0 moved by (i+1) mm along (0.6, 0, 0.8) and
// turned by (i+1)·0.01 rad about a fixed axis: errors 1..20 mm and
// 0.01..0.20 rad, whose mean, median and p95 are known (interpolated at
// positions 9.5 and 18.05 of the 20 sorted values: core/quantile.hpp).
TEST(SpatialErrors, PositionAndRotationAreTheHandWorkedOffsets) {
  const auto robot = panda();
  const Eigen::Isometry3d T = robot->tip_pose(theta0());
  const int N = 20;
  RowMatrixXd thetas(N, 7), targets(N, 7);
  const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 2) / 3.0;
  for (int i = 0; i < N; ++i) {
    thetas.row(i) = theta0().transpose();
    const Eigen::Vector3d p = T.translation() + 1e-3 * (i + 1) * Eigen::Vector3d(0.6, 0, 0.8);
    Eigen::Quaterniond q(Eigen::AngleAxisd(0.01 * (i + 1), axis).toRotationMatrix() * T.linear());
    if (i % 2) q.coeffs() *= -1.0;  // −q is the same rotation
    targets.row(i) << p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z();
  }
  const SpatialErrorStats s = spatial_error_stats(*robot, thetas, targets);
  EXPECT_EQ(s.count, N);
  EXPECT_NEAR(s.position.mean, 10.5e-3, 1e-12);
  EXPECT_NEAR(s.position.median, 10.5e-3, 1e-12);
  EXPECT_NEAR(s.position.p95, 19.05e-3, 1e-12);
  EXPECT_NEAR(s.rotation.mean, 0.105, 1e-7);
  EXPECT_NEAR(s.rotation.median, 0.105, 1e-7);
  EXPECT_NEAR(s.rotation.p95, 0.1905, 1e-7);
  EXPECT_EQ(s.within_limits, 1.0);
}

TEST(SpatialErrors, LimitsAndPositionOnlyTask) {
  const auto robot = panda(PoseTask::kPosition);
  RowMatrixXd thetas(2, 7), targets(2, 3);
  thetas.row(0) = theta0().transpose();
  thetas.row(1) = theta0().transpose();
  thetas(1, 3) = 0.5;  // joint 4's upper limit is -0.0698
  targets.row(0) = robot->forward(theta0()).transpose();
  targets.row(1) = robot->forward(thetas.row(1).transpose()).transpose();
  const JointPrior prior = JointPrior::uniform(robot->lower_limits(), robot->upper_limits());
  const SpatialErrorStats s = spatial_error_stats(*robot, thetas, targets, &prior);
  EXPECT_NEAR(s.position.mean, 0.0, 1e-15);
  EXPECT_EQ(s.rotation.mean, -1);  // no rotation in a position-only task
  EXPECT_EQ(s.within_limits, 0.5);
}

TEST(SpatialErrors, RefusesOtherRobotsAndSizes) {
  const PlanarChain planar = paper_arm(4);
  innik::testing::expect_invalid(
      [&] { spatial_error_stats(planar, RowMatrixXd(1, 4), RowMatrixXd(1, 2)); }, "robot");
  const auto robot = panda();
  innik::testing::expect_invalid(
      [&] { spatial_error_stats(*robot, RowMatrixXd(2, 6), RowMatrixXd(2, 7)); }, "thetas");
  innik::testing::expect_invalid(
      [&] { spatial_error_stats(*robot, RowMatrixXd(2, 7), RowMatrixXd(3, 7)); }, "targets");
}

}  // namespace
}  // namespace innik
