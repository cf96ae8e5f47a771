#include "innik/robot/pose_target.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "expect_invalid.hpp"

namespace innik {
namespace {

using innik::testing::expect_invalid;

TEST(PoseTarget, ParsesFullAndPositionTargets) {
  const PoseTarget full = parse_pose_target("0.4, -0.1,0.5,1,0,0,0");
  EXPECT_EQ(full.task, PoseTask::kFull);
  ASSERT_EQ(full.values.size(), 7);
  EXPECT_EQ(full.values[1], -0.1);
  EXPECT_EQ(full.values[3], 1.0);
  const PoseTarget position = parse_pose_target("0.4,-0.1,0.5");
  EXPECT_EQ(position.task, PoseTask::kPosition);
  EXPECT_EQ(position.values.size(), 3);
}

TEST(PoseTarget, NormalisesNearUnitQuaternionsAndMakesQwNonNegative) {
  Eigen::VectorXd v(7);
  v << 0, 0, 0, -0.5004, -0.5, 0.5, -0.5;  // norm 1.0002, qw < 0
  const PoseTarget t = pose_target(v);
  EXPECT_NEAR(t.values.tail(4).norm(), 1.0, 1e-15);
  EXPECT_GT(t.values[3], 0.0);
  EXPECT_NEAR(t.values[4], 0.5 / v.tail(4).norm(), 1e-15);
}

TEST(PoseTarget, RefusesFarQuaternionsNanAndWrongCounts) {
  expect_invalid([] { parse_pose_target("0,0,0,1.002,0,0,0"); }, "--pose: quaternion");
  expect_invalid([] { parse_pose_target("0,0,0,0,0,0,0"); }, "norm 0");
  expect_invalid([] { parse_pose_target("0,0,nan"); }, "--pose[2]: must be finite");
  expect_invalid([] { parse_pose_target("0,0,0,nan,0,0,0"); }, "--pose[3]");
  expect_invalid([] { parse_pose_target("1,2"); }, "expected 3 values");
  expect_invalid([] { parse_pose_target("1,2,x"); }, "'x' is not a number");
  expect_invalid([] { parse_pose_target("1,2,3,"); }, "trailing comma");
  expect_invalid([] { parse_pose_target(""); }, "got 0");
}

TEST(PoseTarget, FromIsometry) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << 0.1, 0.2, 0.3;
  T.linear() = Eigen::AngleAxisd(-2.5, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const PoseTarget t = pose_target(T);
  ASSERT_EQ(t.values.size(), 7);
  const Eigen::Quaterniond q(t.values[3], t.values[4], t.values[5], t.values[6]);
  EXPECT_GE(q.w(), 0.0);
  EXPECT_LT((q.toRotationMatrix() - T.linear()).norm(), 1e-15);
  T.linear()(0, 1) = 0.5;
  expect_invalid([&] { pose_target(T, "target"); }, "target: not a finite rigid");
}

}  // namespace
}  // namespace innik
