#include "innik/robot/kinematics.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "expect_invalid.hpp"

#include <cmath>

#include "innik/core/random.hpp"

namespace innik {
namespace {

using innik::testing::expect_invalid;

using ::testing::HasSubstr;

TEST(PlanarChain, StraightArmReachesSumOfLengths) {
  const PlanarChain arm = paper_arm(4);  // 0.5, 0.5, 0.5, 1.0
  const Eigen::VectorXd pose = arm.forward(Eigen::VectorXd::Zero(4));
  EXPECT_DOUBLE_EQ(pose[0], 2.5);
  EXPECT_DOUBLE_EQ(pose[1], 0.0);
  EXPECT_DOUBLE_EQ(arm.reach(), 2.5);
}

TEST(PlanarChain, RightAngles) {
  const PlanarChain arm({1.0, 2.0, 3.0});
  // θ = (π/2, -π/2, π/2): link 1 up, link 2 right, link 3 up.
  Eigen::VectorXd theta(3);
  theta << M_PI / 2, -M_PI / 2, M_PI / 2;
  const Eigen::VectorXd pose = arm.forward(theta);
  EXPECT_NEAR(pose[0], 2.0, 1e-15);
  EXPECT_NEAR(pose[1], 4.0, 1e-15);
  // The first joint alone at π/2 turns the straight arm to the y axis.
  theta << M_PI / 2, 0, 0;
  EXPECT_NEAR(arm.forward(theta)[0], 0.0, 1e-15);
  EXPECT_NEAR(arm.forward(theta)[1], 6.0, 1e-15);
}

TEST(PlanarChain, FoldedBack) {
  const PlanarChain arm = paper_arm(4);
  // 0.5 out, then folded back twice: 0.5 - 0.5 + 0.5 - 1.0 = -0.5.
  Eigen::VectorXd theta(4);
  theta << 0, M_PI, M_PI, M_PI;
  const Eigen::VectorXd pose = arm.forward(theta);
  EXPECT_NEAR(pose[0], -0.5, 1e-15);
  EXPECT_NEAR(pose[1], 0.0, 1e-15);
}

TEST(PlanarChain, JacobianHandWorkedStraightArm) {
  const PlanarChain arm({1.0, 2.0});
  const Eigen::MatrixXd J = arm.jacobian(Eigen::VectorXd::Zero(2));
  // Straight along x: ∂x/∂θ = 0, ∂y/∂θ_1 = 3, ∂y/∂θ_2 = 2.
  EXPECT_DOUBLE_EQ(J(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(J(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(J(1, 0), 3.0);
  EXPECT_DOUBLE_EQ(J(1, 1), 2.0);
}

// Ceres' rule: |Ja - Jn| / max(|Ja|, |Jn|), with an absolute floor for
// entries that are zero analytically.
TEST(PlanarChain, JacobianMatchesCentralDifferences) {
  Rng rng(7);
  for (int dof : {4, 5, 6}) {
    const PlanarChain arm = paper_arm(dof);
    double worst = 0.0;
    for (int trial = 0; trial < 100; ++trial) {
      Eigen::VectorXd theta(dof);
      for (int j = 0; j < dof; ++j) theta[j] = 3.0 * rng.normal();
      const Eigen::MatrixXd J = arm.jacobian(theta);
      const double h = 1e-6;
      for (int j = 0; j < dof; ++j) {
        Eigen::VectorXd plus = theta, minus = theta;
        plus[j] += h;
        minus[j] -= h;
        const Eigen::VectorXd d = (arm.forward(plus) - arm.forward(minus)) / (2 * h);
        for (int r = 0; r < 2; ++r) {
          const double scale = std::max({std::abs(J(r, j)), std::abs(d[r]), 1e-2});
          worst = std::max(worst, std::abs(J(r, j) - d[r]) / scale);
        }
      }
    }
    EXPECT_LT(worst, 1e-7) << "dof " << dof;
  }
}

TEST(PlanarChain, BatchEqualsRowByRowExactly) {
  const PlanarChain arm = paper_arm(6);
  Rng rng(3);
  RowMatrixXd thetas(257, 6);
  for (Eigen::Index i = 0; i < thetas.size(); ++i) thetas.data()[i] = rng.normal();
  const RowMatrixXd poses = arm.forward_batch(thetas);
  ASSERT_EQ(poses.rows(), 257);
  ASSERT_EQ(poses.cols(), 2);
  for (Eigen::Index i = 0; i < thetas.rows(); ++i) {
    const Eigen::VectorXd p = arm.forward(thetas.row(i).transpose());
    EXPECT_EQ(poses(i, 0), p[0]);
    EXPECT_EQ(poses(i, 1), p[1]);
  }
}

TEST(PlanarChain, PaperArms) {
  for (int dof : {4, 5, 6}) {
    const PlanarChain arm = paper_arm(dof);
    ASSERT_EQ(arm.dof(), dof);
    EXPECT_EQ(arm.pose_dim(), 2);
    for (int i = 0; i < dof - 1; ++i) EXPECT_EQ(arm.link_lengths()[i], 0.5);
    EXPECT_EQ(arm.link_lengths().back(), 1.0);
  }
}

TEST(PlanarChain, IdRoundTrips) {
  const PlanarChain arm({0.25, 0.1, 1.0 / 3.0});
  const auto copy = robot_from_id(arm.id());
  EXPECT_EQ(copy->id(), arm.id());
  Eigen::VectorXd theta(3);
  theta << 0.1, -0.7, 2.0;
  EXPECT_EQ(copy->forward(theta), arm.forward(theta));
  EXPECT_THROW(robot_from_id("spherical[1]"), std::invalid_argument);
  EXPECT_THROW(robot_from_id("planar[1,x]"), std::invalid_argument);
}

TEST(PlanarChain, RejectsBadArguments) {
  expect_invalid([] { PlanarChain({1.0}); }, "link_lengths");
  expect_invalid([] { PlanarChain({}); }, "link_lengths");
  expect_invalid([] { PlanarChain({1.0, 0.0}); }, "link_lengths[1]");
  expect_invalid([] { PlanarChain({-1.0, 1.0}); }, "link_lengths[0]");
  expect_invalid([] { PlanarChain({1.0, NAN}); }, "link_lengths[1]");
  expect_invalid([] { PlanarChain({INFINITY, 1.0}); }, "link_lengths[0]");
  expect_invalid([] { paper_arm(1); }, "dof");
  const PlanarChain arm = paper_arm(4);
  expect_invalid([&] { arm.forward(Eigen::VectorXd::Zero(3)); }, "theta");
  expect_invalid([&] { arm.jacobian(Eigen::VectorXd::Zero(5)); }, "theta");
  expect_invalid([&] { arm.forward_batch(RowMatrixXd::Zero(2, 5)); }, "thetas");
}

}  // namespace
}  // namespace innik
