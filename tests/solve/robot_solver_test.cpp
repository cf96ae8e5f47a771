// innik::Solver, the front door: URDF and planar robots, learned seeders,
// solve_near, the accept predicate, the summary and its budgets, bad input.
#include "innik/solve/robot_solver.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "innik/core/random.hpp"
#include "innik/robot/ik_error.hpp"
#include "innik/robot/prior.hpp"
#include "innik/robot/urdf.hpp"
#include "innik/solve/solver.hpp"

namespace innik {
namespace {

using ::testing::HasSubstr;

std::shared_ptr<const Robot> panda() {
  static const std::shared_ptr<const Robot> robot =
      load_urdf(std::string(INNIK_SOURCE_DIR) + "/robots/panda.urdf");
  return robot;
}

// A reachable target: the pose of a configuration uniform within the limits.
Eigen::VectorXd random_pose(const Robot& robot, Rng& rng, Eigen::VectorXd* q = nullptr) {
  Eigen::VectorXd theta(robot.dof());
  uniform_within_limits(robot, rng, theta.data());
  if (q) *q = theta;
  return robot.forward(theta);
}

// A count of starts, no clock: results that do not depend on the load of a
// shared machine (the 5 ms default cap ran out under ctest -j2).
SolverOptions budget() {
  SolverOptions o;
  o.time_cap = 0;
  o.max_starts = 500;
  return o;
}

// Each solution checked against the forward kinematics on its own.
void expect_exact(const Robot& robot, const Solutions& s, double tolerance) {
  for (const Solution& x : s.solutions) {
    ASSERT_TRUE(x.converged);
    double p = -1, r = -1;
    split_pose_error(robot, x.joints.data(), s.pose.data(), &p, &r);
    EXPECT_LE(p, tolerance);
    EXPECT_LE(r, tolerance);
    EXPECT_DOUBLE_EQ(x.position_error, p);
    EXPECT_DOUBLE_EQ(x.rotation_error, r);
    EXPECT_TRUE(within_robot_limits(robot, x.joints.data()));
  }
}

TEST(Solver, PandaGivesKDistinctExactSolutionsWithinLimits) {
  const Solver solver(panda(), budget());
  Rng rng(11);
  for (int t = 0; t < 5; ++t) {
    const Solutions s = solver.solve(random_pose(*panda(), rng), 5);
    ASSERT_EQ(s.size(), 5);
    expect_exact(*panda(), s, 1e-6);
    EXPECT_EQ(s.summary.termination, SolveTermination::kFoundK);
    EXPECT_GE(s.summary.starts, 5);
    for (int i = 0; i < s.size(); ++i) {
      for (int j = 0; j < i; ++j) {
        EXPECT_GT((s.solutions[i].joints - s.solutions[j].joints).cwiseAbs().maxCoeff(), 1e-2);
      }
    }
  }
}

TEST(Solver, TransformTargetEqualsItsPoseVector) {
  const Solver solver(panda());
  Rng rng(3);
  const Eigen::VectorXd pose = random_pose(*panda(), rng);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = pose.head<3>();
  T.linear() = Eigen::Quaterniond(pose[3], pose[4], pose[5], pose[6]).toRotationMatrix();
  SolverOptions o;
  o.time_cap = 0;
  o.max_starts = 40;
  const Solver budget(panda(), o);
  const Solutions a = budget.solve(pose, 3), b = budget.solve(T, 3);
  // The same target to rounding (the quaternion goes through a rotation
  // matrix), so its own random starts may differ in the last bit's hash:
  // each transform solution must solve the vector's target exactly.
  ASSERT_EQ(b.pose.size(), 7);
  const double sign = b.pose[3] * pose[3] < 0 ? -1 : 1;  // q and −q alike
  EXPECT_LE((b.pose.head<3>() - pose.head<3>()).norm(), 1e-12);
  EXPECT_LE((sign * b.pose.tail<4>() - pose.tail<4>()).norm(), 1e-12);
  ASSERT_EQ(a.size(), 3);
  ASSERT_EQ(b.size(), 3);
  for (const Solution& x : b.solutions) {
    EXPECT_TRUE(x.converged);
    double p = -1, r = -1;
    split_pose_error(*panda(), x.joints.data(), pose.data(), &p, &r);
    EXPECT_LE(p, 1e-6);
    EXPECT_LE(r, 1e-6);
  }
}

TEST(Solver, StartBudgetGivesTheSameSolutionsEveryTime) {
  SolverOptions o;
  o.time_cap = 0;  // no clock: only the seed and the budget decide
  o.max_starts = 30;
  o.seed = 5;
  const Solver solver(panda(), o);
  Rng rng(5);
  const Eigen::VectorXd pose = random_pose(*panda(), rng);
  const Solutions a = solver.solve(pose, 100), b = solver.solve(pose, 100);
  EXPECT_EQ(a.summary.termination, SolveTermination::kStartBudget);
  EXPECT_EQ(a.summary.starts, 30);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GE(a.size(), 5);
  for (int i = 0; i < a.size(); ++i) EXPECT_EQ(a.solutions[i].joints, b.solutions[i].joints);
}

TEST(Solver, BatchEqualsOneByOneOnTwoThreads) {
  SolverOptions o;
  o.time_cap = 0;
  o.max_starts = 20;
  const Solver solver(panda(), o);
  Rng rng(8);
  RowMatrixXd poses(6, 7);
  for (int i = 0; i < poses.rows(); ++i) poses.row(i) = random_pose(*panda(), rng).transpose();
  const std::vector<Solutions> batch = solver.solve_batch(poses, 4, 2);
  ASSERT_EQ(batch.size(), 6u);
  for (int i = 0; i < poses.rows(); ++i) {
    const Solutions one = solver.solve(poses.row(i).transpose(), 4);
    ASSERT_EQ(batch[i].size(), one.size());
    for (int j = 0; j < one.size(); ++j) {
      EXPECT_EQ(batch[i].solutions[j].joints, one.solutions[j].joints);
    }
  }
}

// A robot's control loop: the target moved a little from where the arm is.
TEST(Solver, SolveNearReturnsTheSolutionClosestToTheCurrentConfiguration) {
  const Solver solver(panda(), budget());
  Rng rng(21);
  const Eigen::VectorXd lo = panda()->lower_limits(), hi = panda()->upper_limits();
  int close = 0;
  constexpr int kTargets = 200;
  for (int t = 0; t < kTargets; ++t) {
    Eigen::VectorXd q(7);
    uniform_within_limits(*panda(), rng, q.data());
    Eigen::VectorXd moved = q;
    for (int j = 0; j < 7; ++j) moved[j] += 0.1 * (2 * rng.uniform() - 1);
    moved = moved.cwiseMax(lo).cwiseMin(hi);
    const Solutions s = solver.solve_near(panda()->forward(moved), q, 3);
    ASSERT_GE(s.size(), 1);
    expect_exact(*panda(), s, 1e-6);
    if ((s.solutions.front().joints - q).cwiseAbs().maxCoeff() <= 0.2) ++close;
    for (int i = 1; i < s.size(); ++i) {
      EXPECT_LE((s.solutions[i - 1].joints - q).norm(), (s.solutions[i].joints - q).norm());
    }
  }
  EXPECT_GE(close, kTargets * 99 / 100);
}

TEST(Solver, AcceptPredicateDecidesWhatCountsTowardsK) {
  SolverOptions o;
  o.time_cap = 0;
  o.max_starts = 200;
  o.accept = [](const Eigen::VectorXd& q) { return q[0] <= 0; };
  const Solver solver(panda(), o);
  Rng rng(2);
  int rejected = 0;
  for (int t = 0; t < 5; ++t) {
    const Solutions s = solver.solve(random_pose(*panda(), rng), 6);
    rejected += s.summary.rejected;
    for (const Solution& x : s.solutions) {
      if (x.converged) {
        EXPECT_LE(x.joints[0], 0.0);
      }
    }
  }
  EXPECT_GT(rejected, 0);  // half the joint range is refused
}

TEST(Solver, TargetBeyondReachIsNoErrorAndStopsAtOnce) {
  const Solver solver(panda());
  Eigen::VectorXd far(7);
  far << 10, 0, 0, 1, 0, 0, 0;
  const Solutions s = solver.solve(far, 5);
  EXPECT_EQ(s.summary.termination, SolveTermination::kUnreachable);
  EXPECT_EQ(s.summary.starts, 1);
  ASSERT_EQ(s.size(), 1);
  EXPECT_FALSE(s.solutions[0].converged);
  EXPECT_GT(s.solutions[0].position_error, 8.0);
}

TEST(Solver, PlanarArmWithRandomStarts) {
  const Solver solver(std::make_shared<PlanarChain>(paper_arm(4)), budget());
  const Solutions s = solver.solve(Eigen::Vector2d(1.5, 0.8), 5);
  ASSERT_EQ(s.size(), 5);
  for (const Solution& x : s.solutions) {
    EXPECT_TRUE(x.converged);
    EXPECT_LE((paper_arm(4).forward(x.joints) - Eigen::Vector2d(1.5, 0.8)).norm(), 1e-6);
  }
}

// The model's unrefined seeds are the loop's first starts.
TEST(Solver, ModelSeedsAreTheFirstStarts) {
  auto model = std::make_shared<const IkModel>(
      load_model(std::string(INNIK_SOURCE_DIR) + "/models/planar4-expost-w32.innik"));
  SolverOptions o;
  o.time_cap = 0;
  o.max_starts = 100;
  const Solver solver(model, o);
  EXPECT_THAT(solver.name(), HasSubstr("model:"));
  const Eigen::Vector2d pose(1.5, 0.8);
  const Solutions s = solver.solve(pose, 3);
  SolveOptions seeds;
  seeds.refine_seeds = false;
  const Solutions model_seeds = IkSolver(model, seeds).solve(pose, 3 * o.starts_per_k);
  ASSERT_EQ(s.size(), 3);
  for (const Solution& x : s.solutions) {
    EXPECT_TRUE(x.converged);
    const bool from_model =
        std::any_of(model_seeds.solutions.begin(), model_seeds.solutions.end(),
                    [&](const Solution& m) { return (m.seed - x.seed).norm() == 0; });
    EXPECT_TRUE(from_model) << "seed " << x.seed.transpose();
  }
}

void expect_invalid(const std::function<void()>& f, const std::string& names) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one naming " << names;
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr(names));
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}

TEST(Solver, BadInputNamesTheArgument) {
  const Solver solver(panda());
  Eigen::VectorXd pose(7);
  pose << 0.4, 0.2, 0.5, 0, 1, 0, 0;
  expect_invalid([&] { solver.solve(Eigen::VectorXd::Zero(6), 1); }, "pose");
  Eigen::VectorXd nan = pose;
  nan[1] = std::nan("");
  expect_invalid([&] { solver.solve(nan, 1); }, "pose");
  Eigen::VectorXd zero_q = pose;
  zero_q.tail<4>().setZero();
  expect_invalid([&] { solver.solve(zero_q, 1); }, "pose");
  expect_invalid([&] { solver.solve(pose, 0); }, "k");
  expect_invalid([&] { solver.solve(pose, kMaxSolutions + 1); }, "k");
  expect_invalid([&] { solver.solve_near(pose, Eigen::VectorXd::Zero(6)); }, "q_current");
  expect_invalid([&] { solver.solve_near(pose, Eigen::VectorXd::Constant(7, INFINITY)); },
                 "q_current");
  expect_invalid([&] { solver.solve_batch(RowMatrixXd::Zero(2, 3), 1); }, "poses");
  expect_invalid([&] { Solver(std::shared_ptr<const Robot>()); }, "robot");
  auto with = [](auto set) {
    SolverOptions o;
    set(o);
    return o;
  };
  expect_invalid([&] { Solver(panda(), with([](SolverOptions& o) { o.time_cap = -1; })); },
                 "time_cap");
  expect_invalid([&] { Solver(panda(), with([](SolverOptions& o) { o.time_cap = 1e300; })); },
                 "time_cap");
  expect_invalid([&] { Solver(panda(), with([](SolverOptions& o) { o.time_cap = 0; })); },
                 "max_starts");
  expect_invalid([&] { Solver(panda(), with([](SolverOptions& o) { o.position_tolerance = 0; })); },
                 "position_tolerance");
  expect_invalid([&] { Solver(panda(), with([](SolverOptions& o) { o.local_method = "magic"; })); },
                 "local_method");
  expect_invalid([&] { Solver(panda(), with([](SolverOptions& o) { o.temperature = NAN; })); },
                 "temperature");
}

}  // namespace
}  // namespace innik
