#include "innik/solve/lookup.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "expect_invalid.hpp"

#include "innik/data/dataset.hpp"
#include "innik/robot/kinematics.hpp"
#include "innik/robot/prior.hpp"

namespace innik {
namespace {

using ::testing::HasSubstr;

std::shared_ptr<const Robot> arm(int dof) { return std::make_shared<PlanarChain>(paper_arm(dof)); }

DataSplits make_data(int dof, std::int64_t samples, std::int64_t test, std::uint64_t seed) {
  DatasetOptions o;
  o.samples = samples;
  o.validation = 1;
  o.test = test;
  o.seed = seed;
  o.threads = 1;
  return generate_dataset(paper_arm(dof), JointPrior::paper(dof), o);
}

using innik::testing::expect_invalid;

TEST(PoseLookup, ReturnsTheExactNearestTrainingSamples) {
  const DataSplits data = make_data(4, 2000, 50, 3);
  const PoseLookup table(data.train);
  ASSERT_EQ(table.size(), data.train.size());
  EXPECT_EQ(table.dof(), 4);
  EXPECT_EQ(table.pose_dim(), 2);
  const Eigen::Index n = data.train.size();
  for (int q = 0; q < data.test.size(); ++q) {
    const Eigen::VectorXd pose = data.test.pose.row(q).transpose();
    // Brute force: every training pose's squared distance, sorted.
    std::vector<double> d2(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
      d2[static_cast<std::size_t>(i)] = (data.train.pose.row(i).transpose() - pose).squaredNorm();
    }
    std::vector<std::int64_t> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::int64_t a, std::int64_t b) { return d2[a] < d2[b]; });
    for (int k : {1, 7, 25}) {
      const std::vector<std::int64_t> got = table.nearest(pose, k);
      ASSERT_EQ(got.size(), static_cast<std::size_t>(k));
      const std::vector<std::int64_t> want(order.begin(), order.begin() + k);
      EXPECT_EQ(got, want) << "query " << q << ", k = " << k;
      const RowMatrixXd seeds = table.lookup_seeds(pose, k);
      ASSERT_EQ(seeds.rows(), k);
      ASSERT_EQ(seeds.cols(), 4);
      for (int i = 0; i < k; ++i) EXPECT_EQ(seeds.row(i), data.train.theta.row(want[i]));
    }
  }
  // The whole table.
  EXPECT_EQ(table.nearest(data.test.pose.row(0).transpose(), static_cast<int>(n)).size(),
            static_cast<std::size_t>(n));
}

TEST(PoseLookup, BadInputsThrow) {
  const DataSplits data = make_data(4, 200, 10, 1);
  const PoseLookup table(data.train);
  Eigen::VectorXd pose = data.test.pose.row(0).transpose();
  expect_invalid([&] { table.nearest(Eigen::VectorXd::Zero(3), 1); }, "pose");
  pose[1] = std::numeric_limits<double>::quiet_NaN();
  expect_invalid([&] { table.lookup_seeds(pose, 1); }, "pose");
  pose[1] = std::numeric_limits<double>::infinity();
  expect_invalid([&] { table.lookup_seeds(pose, 1); }, "pose");
  pose = data.test.pose.row(0).transpose();
  expect_invalid([&] { table.nearest(pose, 0); }, "k");
  expect_invalid([&] { table.nearest(pose, static_cast<int>(table.size()) + 1); }, "k");
  Dataset empty;
  empty.theta.resize(0, 4);
  empty.pose.resize(0, 2);
  expect_invalid([&] { PoseLookup t(empty); }, "data");
  Dataset mismatched = data.train;
  mismatched.pose.conservativeResize(mismatched.pose.rows() - 1, 2);
  expect_invalid([&] { PoseLookup t(mismatched); }, "data");
}

// The statistical guard: with k = 1 the nearest training sample refines onto
// almost every reachable target, and every solution reported converged
// really reaches it.
TEST(LookupSolver, ConvergesOnReachableTargetsOfPaperArm4) {
  const auto robot = arm(4);
  const DataSplits data = make_data(4, 101001, 1000, 7);  // 100 000 training samples
  const LookupSolver solver(robot, JointPrior::paper(4), data.train);
  const double tol = solver.options().refine.tolerance;
  int converged = 0;
  for (Eigen::Index i = 0; i < data.test.size(); ++i) {
    const Eigen::VectorXd pose = data.test.pose.row(i).transpose();
    const Solutions s = solver.solve(pose, 1);
    ASSERT_EQ(s.size(), 1);
    EXPECT_EQ(s.pose, pose);
    const Solution& sol = s.solutions[0];
    // The seed is the nearest training sample, unrefined.
    EXPECT_EQ(sol.seed.transpose(), solver.table().lookup_seeds(pose, 1).row(0));
    EXPECT_NEAR(sol.seed_error, (robot->forward(sol.seed) - pose).norm(), 1e-15);
    EXPECT_GE(sol.iterations, 0);
    EXPECT_GE(sol.seconds, 0);
    if (sol.converged) {
      ++converged;
      const double reached = (robot->forward(sol.joints) - pose).norm();
      EXPECT_LE(reached, tol) << "pose " << i;
      EXPECT_LE(sol.error, tol);
    }
  }
  EXPECT_GE(converged, 999) << "of 1000";
}

TEST(LookupSolver, SolvesKDistinctSeedsDeterministically) {
  const auto robot = arm(5);
  const DataSplits data = make_data(5, 20100, 100, 2);
  const LookupSolver solver(robot, JointPrior::paper(5), data.train);
  const Eigen::VectorXd pose = data.test.pose.row(3).transpose();
  const Solutions a = solver.solve(pose, 10);
  const Solutions b = solver.solve(pose, 10);
  ASSERT_EQ(a.size(), 10);
  const RowMatrixXd seeds = solver.table().lookup_seeds(pose, 10);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(a.solutions[i].seed.transpose(), seeds.row(i));
    EXPECT_EQ(a.solutions[i].joints, b.solutions[i].joints);
    EXPECT_TRUE(a.solutions[i].converged);
    // Seeds come nearest first.
    if (i > 0) {
      EXPECT_GE(a.solutions[i].seed_error, a.solutions[i - 1].seed_error);
    }
  }
  EXPECT_GE(a.seconds, 0);
}

TEST(LookupSolver, BadInputsThrowNamingTheArgument) {
  const auto robot = arm(4);
  const DataSplits data = make_data(4, 300, 10, 4);
  const LookupSolver solver(robot, JointPrior::paper(4), data.train);
  Eigen::VectorXd pose = data.test.pose.row(0).transpose();
  expect_invalid([&] { solver.solve(Eigen::VectorXd::Zero(3), 1); }, "pose");
  expect_invalid([&] { solver.solve(Eigen::VectorXd::Zero(1), 1); }, "pose");
  pose[0] = std::numeric_limits<double>::quiet_NaN();
  expect_invalid([&] { solver.solve(pose, 1); }, "pose");
  pose[0] = -std::numeric_limits<double>::infinity();
  expect_invalid([&] { solver.solve(pose, 1); }, "pose");
  pose = data.test.pose.row(0).transpose();
  expect_invalid([&] { solver.solve(pose, 0); }, "k");
  expect_invalid([&] { solver.solve(pose, -3); }, "k");
  expect_invalid([&] { solver.solve(pose, static_cast<int>(data.train.size()) + 1); }, "k");
  expect_invalid([&] { solver.solve(pose, kMaxSolutions + 1); }, "k");
  // Construction.
  expect_invalid([&] { LookupSolver s(nullptr, JointPrior::paper(4), data.train); }, "robot");
  expect_invalid([&] { LookupSolver s(robot, JointPrior::paper(5), data.train); }, "prior");
  expect_invalid([&] { LookupSolver s(arm(5), JointPrior::paper(5), data.train); }, "train");
  LookupOptions bad;
  bad.refine.tolerance = -1;
  expect_invalid([&] { LookupSolver s(robot, JointPrior::paper(4), data.train, bad); },
                 "tolerance");
  // An unreachable target is no error.
  const Solutions far = solver.solve((Eigen::VectorXd(2) << 10, 0).finished(), 2);
  ASSERT_EQ(far.size(), 2);
  EXPECT_FALSE(far.solutions[0].converged);
  EXPECT_GT(far.solutions[0].error, 7);
}

}  // namespace
}  // namespace innik
