#include "innik/robot/feature_view.hpp"

#include <gtest/gtest.h>

#include <random>

#include "expect_invalid.hpp"
#include "innik/data/feature_dataset.hpp"
#include "innik/robot/urdf.hpp"

namespace innik {
namespace {

using testing::expect_invalid;
using RowJ = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

std::shared_ptr<const Robot> panda(PoseTask task = PoseTask::kFull) {
  UrdfOptions o;
  o.task = task;
  return load_urdf(std::string(INNIK_SOURCE_DIR) + "/robots/panda.urdf", o);
}

Eigen::VectorXd random_theta(const Robot& robot, std::mt19937_64& rng) {
  const Eigen::VectorXd lo = robot.lower_limits(), hi = robot.upper_limits();
  std::uniform_real_distribution<double> u(0, 1);
  Eigen::VectorXd t(robot.dof());
  for (int j = 0; j < robot.dof(); ++j) t[j] = lo[j] + (hi[j] - lo[j]) * u(rng);
  return t;
}

TEST(FeatureView, WidthIsFeaturesPlusTheSolutionSetsDimension) {
  EXPECT_EQ(expost_width(*panda()), 10);                      // 9 features + (7 − 6)
  EXPECT_EQ(expost_width(*panda(PoseTask::kPosition)), 7);    // 3 + (7 − 3)
  EXPECT_EQ(expost_width(*std::make_shared<PlanarChain>(paper_arm(4))), 4);
}

// The features are pose_features of the pose, and the 9 × 12 Jacobian
// (padding columns zero) matches central differences of the features.
TEST(FeatureView, FeaturesAndJacobianMatchThePoseAndCentralDifferences) {
  const auto robot = panda();
  const PaddedFeatureView view(robot, 12);
  ASSERT_EQ(view.dof(), 12);
  ASSERT_EQ(view.pose_dim(), 9);
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd theta = Eigen::VectorXd::Zero(12);
    theta.head(7) = random_theta(*robot, rng);
    theta.tail(5).setConstant(0.3);  // the padding moves nothing
    Eigen::VectorXd f(9), pose(7), want(9);
    RowJ J(9, 12);
    view.evaluate(theta.data(), f.data(), J.data());
    robot->evaluate(theta.data(), pose.data(), nullptr);
    robot->pose_features(pose.data(), want.data());
    EXPECT_LT((f - want).cwiseAbs().maxCoeff(), 1e-12);
    const double h = 1e-6;
    for (int c = 0; c < 12; ++c) {
      Eigen::VectorXd up(9), down(9), probe = theta;
      probe[c] += h;
      view.evaluate(probe.data(), up.data(), nullptr);
      probe[c] -= 2 * h;
      view.evaluate(probe.data(), down.data(), nullptr);
      const Eigen::VectorXd numeric = (up - down) / (2 * h);
      EXPECT_LT((J.col(c) - numeric).cwiseAbs().maxCoeff(), 1e-7) << "column " << c;
      if (c >= 7) {
        EXPECT_EQ(J.col(c).cwiseAbs().maxCoeff(), 0.0);
      }
    }
  }
}

TEST(FeatureView, PlanarArmIsItsOwnView) {
  const auto arm = std::make_shared<PlanarChain>(paper_arm(4));
  const PaddedFeatureView view(arm, 4);
  const Eigen::VectorXd theta = (Eigen::VectorXd(4) << 0.1, -0.3, 0.5, 0.2).finished();
  EXPECT_EQ(view.forward(theta), arm->forward(theta));
  EXPECT_EQ(view.jacobian(theta), arm->jacobian(theta));
}

TEST(FeatureView, DatasetIsPaddedWithZerosAndCarriesFeatures) {
  const auto robot = panda();
  const PaddedFeatureView view(robot, 10);
  std::mt19937_64 rng(1);
  Dataset set;
  set.theta.resize(3, 7);
  set.pose.resize(3, 7);
  for (int i = 0; i < 3; ++i) {
    set.theta.row(i) = random_theta(*robot, rng).transpose();
    set.pose.row(i) = robot->forward(set.theta.row(i).transpose()).transpose();
  }
  const Dataset out = feature_dataset(view, set);
  ASSERT_EQ(out.theta.cols(), 10);
  ASSERT_EQ(out.pose.cols(), 9);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(out.theta.row(i).head(7), set.theta.row(i));
    EXPECT_EQ(out.theta.row(i).tail(3).cwiseAbs().maxCoeff(), 0.0);
    Eigen::VectorXd f(9);
    view.evaluate(out.theta.row(i).data(), f.data(), nullptr);
    EXPECT_LT((out.pose.row(i).transpose() - f).cwiseAbs().maxCoeff(), 1e-12);
  }
  Dataset wrong = set;
  wrong.pose.conservativeResize(3, 3);
  expect_invalid([&] { feature_dataset(view, wrong); }, "set");
}

TEST(FeatureView, WidthMustHoldTheJointsAndALatent) {
  expect_invalid([] { PaddedFeatureView(panda(), 9); }, "width");   // 9 features, no latent
  expect_invalid([] { PaddedFeatureView(panda(PoseTask::kPosition), 6); }, "width");  // < 7 joints
  expect_invalid([] { PaddedFeatureView(nullptr, 10); }, "robot");
}

}  // namespace
}  // namespace innik
