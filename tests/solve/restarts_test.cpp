// The restart loop and its model-free local methods on a planar arm with
// joint limits (the spatial arms are tested in spatial_solvers_test).
#include "innik/solve/restarts.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "innik/core/random.hpp"
#include "innik/robot/kinematics.hpp"

namespace innik {
namespace {

// The paper's 4-joint arm with limits [-1.2, 1.5] on every joint.
class LimitedArm final : public Robot {
 public:
  int dof() const override { return 4; }
  int pose_dim() const override { return 2; }
  std::string id() const override { return "limited-planar"; }
  void evaluate(const double* theta, double* pose, double* J) const override {
    arm_.evaluate(theta, pose, J);
  }
  double reach() const override { return arm_.reach(); }
  Eigen::VectorXd lower_limits() const override { return Eigen::VectorXd::Constant(4, -1.2); }
  Eigen::VectorXd upper_limits() const override { return Eigen::VectorXd::Constant(4, 1.5); }

 private:
  PlanarChain arm_ = paper_arm(4);
};

std::unique_ptr<LocalIk> make(const std::string& name, std::shared_ptr<const Robot> robot) {
  if (name == "bounded-lm") return make_bounded_lm_ik(robot, 1e-9);
  if (name == "newton") return make_newton_ik(robot, 1e-9);
  return make_slsqp_ik(robot, 1e-9);
}

class RestartsTest : public ::testing::TestWithParam<std::string> {};

// Statistical, fixed seeds, with the hard guard: targets from random
// configurations within the limits are solved (>= 99 %), and every
// solution reported converged is within the limits and reaches its target
// when FK is recomputed here; the k = 5 solutions are pairwise distinct.
TEST_P(RestartsTest, SolvesReachableTargetsWithinLimits) {
  auto robot = std::make_shared<LimitedArm>();
  const auto local = make(GetParam(), robot);
  RestartOptions options;
  options.k = 5;
  options.tolerance = 1e-9;
  options.time_cap = 0.05;
  Rng rng(5);
  int solved = 0;
  const int count = 200;
  for (int i = 0; i < count; ++i) {
    Eigen::VectorXd truth(4);
    for (int j = 0; j < 4; ++j) truth[j] = -1.2 + 2.7 * rng.uniform();
    const Eigen::VectorXd target = robot->forward(truth);
    const Solutions s = solve_with_restarts(*local, target, options);
    ASSERT_GE(s.size(), 1);
    solved += s.num_converged() > 0;
    for (int a = 0; a < s.size(); ++a) {
      const Solution& x = s.solutions[a];
      if (!x.converged) continue;
      ASSERT_TRUE(within_robot_limits(*robot, x.joints.data()));
      ASSERT_LE((robot->forward(x.joints) - target).norm(), 1e-9);
      for (int b = 0; b < a; ++b) {
        EXPECT_GT((x.joints - s.solutions[b].joints).cwiseAbs().maxCoeff(), options.distinct);
      }
    }
  }
  EXPECT_GE(solved, 0.99 * count) << GetParam();
}

TEST_P(RestartsTest, UnreachableTargetIsNotConvergedWithItsBestError) {
  auto robot = std::make_shared<LimitedArm>();
  const auto local = make(GetParam(), robot);
  RestartOptions options;
  options.time_cap = 0.01;
  const Solutions s = solve_with_restarts(*local, Eigen::Vector2d(4.0, 0.0), options);
  ASSERT_EQ(s.size(), 1);
  EXPECT_FALSE(s.solutions[0].converged);
  EXPECT_TRUE(within_robot_limits(*robot, s.solutions[0].joints.data()));
  // The closest point of a 2.5-long arm to (4, 0) is 1.5 away. Damped NR
  // crawls there: the stretched arm is singular, and each DLS step leaves
  // λ²/(σ² + λ²) of the error along the vanishing σ (newton.hpp); measured
  // 1.5011 within the 10 ms cap.
  const double slack = GetParam() == "newton" ? 5e-3 : 1e-6;
  EXPECT_GE(s.solutions[0].error, 1.5 - 1e-9);
  EXPECT_NEAR(s.solutions[0].error, 1.5, slack);
}

// Every solution says why its local method stopped (Solution::termination,
// as refinement reports it): met its error target for the solutions that
// reached their targets, something else for the best-effort one of an
// unreachable target. Measured: 150 of 150 converged solutions
// kReachedTolerance for each method; the unreachable target ends
// function-tolerance (bounded-lm) and max-iterations (newton, slsqp).
TEST_P(RestartsTest, EverySolutionSaysWhyItsMethodStopped) {
  auto robot = std::make_shared<LimitedArm>();
  const auto local = make(GetParam(), robot);
  RestartOptions options;
  options.k = 3;
  options.tolerance = 1e-9;
  options.time_cap = 0.05;
  Rng rng(9);
  int converged = 0, reached = 0;
  for (int i = 0; i < 50; ++i) {
    Eigen::VectorXd truth(4);
    for (int j = 0; j < 4; ++j) truth[j] = -1.2 + 2.7 * rng.uniform();
    const Solutions s = solve_with_restarts(*local, robot->forward(truth), options);
    for (const Solution& x : s.solutions) {
      EXPECT_NE(x.termination, RefineTermination::kNotRun);
      if (!x.converged) continue;
      ++converged;
      reached += x.termination == RefineTermination::kReachedTolerance;
    }
  }
  EXPECT_GE(converged, 100) << GetParam();
  EXPECT_GE(reached, 0.99 * converged) << GetParam() << ": " << reached << " of " << converged;
  options.time_cap = 0.01;
  const Solutions far = solve_with_restarts(*local, Eigen::Vector2d(4.0, 0.0), options);
  ASSERT_EQ(far.size(), 1);
  EXPECT_NE(far.solutions[0].termination, RefineTermination::kNotRun);
  EXPECT_NE(far.solutions[0].termination, RefineTermination::kReachedTolerance)
      << refine_termination_name(far.solutions[0].termination);
}

INSTANTIATE_TEST_SUITE_P(Methods, RestartsTest, ::testing::Values("bounded-lm", "newton", "slsqp"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& c : n) c = c == '-' ? '_' : c;
                           return n;
                         });

TEST(Restarts, FirstStartIsTheMidLimitConfiguration) {
  auto robot = std::make_shared<LimitedArm>();
  EXPECT_TRUE(mid_limits(*robot).isApprox(Eigen::VectorXd::Constant(4, 0.15)));
  const auto local = make_bounded_lm_ik(robot, 1e-9);
  RestartOptions options;
  options.max_starts = 1;
  const Eigen::VectorXd target = robot->forward(Eigen::VectorXd::Constant(4, 0.2));
  const Solutions s = solve_with_restarts(*local, target, options);
  ASSERT_EQ(s.size(), 1);
  EXPECT_TRUE(s.solutions[0].seed.isApprox(Eigen::VectorXd::Constant(4, 0.15)));
}

TEST(Restarts, BadArgumentsThrowNamingThem) {
  auto robot = std::make_shared<LimitedArm>();
  const auto local = make_bounded_lm_ik(robot, 1e-9);
  RestartOptions options;
  EXPECT_THROW(solve_with_restarts(*local, Eigen::Vector3d(1, 0, 0), options),
               std::invalid_argument);
  EXPECT_THROW(solve_with_restarts(*local, Eigen::Vector2d(NAN, 0), options),
               std::invalid_argument);
  options.k = 0;
  try {
    solve_with_restarts(*local, Eigen::Vector2d(1, 0), options);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("k:"), std::string::npos);
  }
}

}  // namespace
}  // namespace innik
