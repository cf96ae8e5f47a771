// KDL's two position solvers as local methods on Panda: from a start near a
// known configuration each reaches its target (checked by forward
// kinematics), reports the errors
// the robot's own pose error gives, stays within the limits, and refuses
// what it cannot do.
#include "innik/solve/kdl_ik.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "expect_invalid.hpp"
#include "innik/robot/urdf.hpp"
#include "shipped_robot.hpp"

namespace innik {
namespace {

std::shared_ptr<const SpatialChain> panda(PoseTask task = PoseTask::kFull) {
  return innik::testing::shipped_robot("panda", task);
}

Eigen::VectorXd truth() {
  Eigen::VectorXd theta(7);
  theta << 0.4, 0.3, -0.2, -1.7, 0.3, 1.9, 0.6;
  return theta;
}

double error_norm(const Robot& robot, const Eigen::VectorXd& theta, const Eigen::VectorXd& target) {
  Eigen::VectorXd e(robot.error_dim());
  robot.pose_error(theta.data(), target.data(), e.data(), nullptr);
  return e.norm();
}

struct Case {
  std::string name;
  std::unique_ptr<LocalIk> local;
};

std::vector<Case> solvers(const std::shared_ptr<const SpatialChain>& arm, double tol) {
  std::vector<Case> out;
  out.push_back({"kdl-nr-jl", make_kdl_nr_jl_ik(arm, tol, 0.5)});
  out.push_back({"kdl-lma", make_kdl_lma_ik(arm, tol, 200)});
  return out;
}

// Starts 0.05 rad off a configuration inside the limits: both reach the
// target by FK and stay near that configuration (Panda's 7 joints have a
// one-parameter family of solutions, so not on it: 0.019 rad measured).
TEST(KdlIk, NearbyStartReachesTheTarget) {
  const auto arm = panda();
  const double tol = 1e-6;
  const Eigen::VectorXd target = arm->forward(truth());
  Eigen::VectorXd start = truth();
  start += Eigen::VectorXd::LinSpaced(7, -0.05, 0.05);
  for (const Case& c : solvers(arm, tol)) {
    SCOPED_TRACE(c.name);
    EXPECT_EQ(c.local->name(), c.name);
    EXPECT_EQ(c.local->robot().id(), arm->id());
    Eigen::VectorXd theta(7);
    const LocalRun run = c.local->run(target.data(), start.data(), theta.data());
    EXPECT_EQ(run.termination, RefineTermination::kReachedTolerance);
    EXPECT_GE(run.iterations, 1);
    EXPECT_NEAR(run.start_error, error_norm(*arm, start, target), 1e-12);
    EXPECT_GT(run.start_error, 0.05);
    EXPECT_NEAR(run.error, error_norm(*arm, theta, target), 1e-15);
    EXPECT_TRUE(within_robot_limits(*arm, theta.data()));
    const Eigen::VectorXd pose = arm->forward(theta);
    EXPECT_LE((pose.head(3) - target.head(3)).norm(), tol);
    EXPECT_LT((theta - truth()).cwiseAbs().maxCoeff(), 0.1);
    // LMA stops on its own weighted error, KDL's default weights 0.01 on
    // the rotation (kdl_ik.cpp does not pass unit weights): its success
    // meets the tolerance in position only (measured: ‖e‖ 1.5e-5 here).
    if (c.name == "kdl-nr-jl") {
      EXPECT_LE(run.error, tol);
    }
  }
}

// A start beyond a limit is clamped into the limits first: its error is
// that of the clamped start.
TEST(KdlIk, StartOutsideTheLimitsIsClampedFirst) {
  const auto arm = panda();
  const Eigen::VectorXd target = arm->forward(truth());
  Eigen::VectorXd start = truth(), clamped = truth();
  start[3] = arm->upper_limits()[3] + 1.0;
  clamped[3] = arm->upper_limits()[3];
  for (const Case& c : solvers(arm, 1e-6)) {
    SCOPED_TRACE(c.name);
    Eigen::VectorXd theta(7);
    const LocalRun run = c.local->run(target.data(), start.data(), theta.data());
    EXPECT_NEAR(run.start_error, error_norm(*arm, clamped, target), 1e-12);
    EXPECT_TRUE(within_robot_limits(*arm, theta.data()));
  }
}

// 3 m away (Panda reaches about 1.2 m): NR-JL iterates until its time cap,
// LMA until its iterations; neither claims success, both end within the
// limits with their true error.
TEST(KdlIk, UnreachableTargetFailsWithItsError) {
  const auto arm = panda();
  Eigen::VectorXd target(7);
  target << 3.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0;
  const Eigen::VectorXd start = mid_limits(*arm);
  const auto nr = make_kdl_nr_jl_ik(arm, 1e-6, 0.02);
  Eigen::VectorXd theta(7);
  const auto t0 = std::chrono::steady_clock::now();
  const LocalRun a = nr->run(target.data(), start.data(), theta.data());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(seconds, 0.02);
  EXPECT_GT(a.iterations, 1);
  EXPECT_NE(a.termination, RefineTermination::kReachedTolerance);
  EXPECT_GT(a.error, 1.5);
  EXPECT_NEAR(a.error, error_norm(*arm, theta, target), 1e-15);
  EXPECT_TRUE(within_robot_limits(*arm, theta.data()));
  const auto lma = make_kdl_lma_ik(arm, 1e-6, 50);
  const LocalRun b = lma->run(target.data(), start.data(), theta.data());
  EXPECT_NE(b.termination, RefineTermination::kReachedTolerance);
  EXPECT_LE(b.iterations, 50);
  EXPECT_GT(b.error, 1.5);
  EXPECT_TRUE(within_robot_limits(*arm, theta.data()));
}

TEST(KdlIk, RefusesWhatItCannotSolve) {
  using innik::testing::expect_invalid;
  const auto arm = panda();
  expect_invalid([&] { make_kdl_nr_jl_ik(nullptr, 1e-6, 1e-3); }, "robot");
  expect_invalid([&] { make_kdl_lma_ik(panda(PoseTask::kPosition), 1e-6); }, "robot");
  expect_invalid([&] { make_kdl_nr_jl_ik(panda(PoseTask::kPosition), 1e-6, 1e-3); }, "robot");
  expect_invalid([&] { make_kdl_nr_jl_ik(arm, 0, 1e-3); }, "tolerance");
  expect_invalid([&] { make_kdl_nr_jl_ik(arm, 1e-6, 0); }, "time_cap");
  expect_invalid([&] { make_kdl_lma_ik(arm, -1, 10); }, "tolerance");
  expect_invalid([&] { make_kdl_lma_ik(arm, 1e-6, 0); }, "max_iterations");
}

}  // namespace
}  // namespace innik
