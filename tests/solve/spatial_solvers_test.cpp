// The solvers on the shipped spatial arms: bounded refinement on the 6-D
// pose error within the joint limits, and every model-free solver's
// solutions checked against forward kinematics.
#include <atomic>
#include <cmath>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "innik/core/random.hpp"
#include "innik/robot/prior.hpp"
#include "innik/robot/urdf.hpp"
#include "innik/solve/model_free.hpp"
#include "innik/solve/refine.hpp"
#include "shipped_robot.hpp"

namespace innik {
namespace {

std::shared_ptr<const SpatialChain> robot(const std::string& name,
                                          PoseTask task = PoseTask::kFull) {
  return innik::testing::shipped_robot(name, task);
}

Eigen::VectorXd uniform_within(const Robot& r, Rng& rng) {
  const Eigen::VectorXd lo = r.lower_limits(), hi = r.upper_limits();
  Eigen::VectorXd t(r.dof());
  for (int j = 0; j < r.dof(); ++j) t[j] = lo[j] + (hi[j] - lo[j]) * rng.uniform();
  return t;
}

// Rotation angle between the target's quaternion and the pose's, from FK
// (evaluate), not from the solvers' own pose error.
double angle_between(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::Quaterniond qa(a[3], a[4], a[5], a[6]), qb(b[3], b[4], b[5], b[6]);
  return qa.angularDistance(qb);
}

class SpatialRefineTest : public ::testing::TestWithParam<std::string> {};

// Statistical with a hard guard: seeds 0.2 rad/joint off a configuration
// within the limits; at least 97 % converge, and every converged solution
// is within the limits with position error <= 1e-6 m and rotation error
// <= 1e-6 rad by FK recomputed here.
TEST_P(SpatialRefineTest, BoundedRefinementReachesTheTargetWithinLimits) {
  const auto arm = robot(GetParam());
  const int n = arm->dof();
  const JointPrior limits(mid_limits(*arm), Eigen::VectorXd::Constant(n, 1.0), arm->lower_limits(),
                          arm->upper_limits());
  RefineOptions options;
  options.backend = RefineBackend::kBoundedLM;
  options.tolerance = 1e-6;
  Rng rng(11);
  int converged = 0;
  const int count = 300;
  for (int i = 0; i < count; ++i) {
    const Eigen::VectorXd truth = uniform_within(*arm, rng);
    const Eigen::VectorXd target = arm->forward(truth);
    Eigen::VectorXd seed = truth, out(n);
    for (int j = 0; j < n; ++j) seed[j] += 0.2 * rng.normal();
    const RefineSummary s = refine(*arm, &limits, target.data(), seed.data(), out.data(), options);
    EXPECT_EQ(s.backend, RefineBackend::kBoundedLM);
    ASSERT_TRUE(within_robot_limits(*arm, out.data())) << s.brief_report();
    if (!s.converged) continue;
    ++converged;
    const Eigen::VectorXd pose = arm->forward(out);
    ASSERT_LE((pose.head(3) - target.head(3)).norm(), 1e-6) << s.brief_report();
    ASSERT_LE(angle_between(pose, target), 1e-6) << s.brief_report();
  }
  EXPECT_GE(converged, 0.97 * count) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Robots, SpatialRefineTest, ::testing::Values("panda", "iiwa7", "ur5"));

class ModelFreeTest : public ::testing::TestWithParam<std::string> {};

// Every solver's converged solutions agree with FK (position and rotation
// within the tolerance) and lie within the limits; most targets solve.
TEST_P(ModelFreeTest, SolutionsAgreeWithForwardKinematics) {
  const auto arm = robot("panda");
  const double tol = 1e-5;
  const auto local = make_model_free_ik(GetParam(), arm, tol, 5e-3);
  RestartOptions o;
  o.tolerance = tol;
  o.time_cap = 20e-3;
  o.k = 2;
  Rng rng(3);
  int solved = 0;
  const int count = 40;
  for (int i = 0; i < count; ++i) {
    const Eigen::VectorXd target = arm->forward(uniform_within(*arm, rng));
    const Solutions s = solve_with_restarts(*local, target, o);
    solved += s.num_converged() > 0;
    for (const Solution& x : s.solutions) {
      if (!x.converged) continue;
      ASSERT_TRUE(within_robot_limits(*arm, x.joints.data()));
      const Eigen::VectorXd pose = arm->forward(x.joints);
      EXPECT_LE((pose.head(3) - target.head(3)).norm(), tol) << GetParam();
      EXPECT_LE(angle_between(pose, target), tol) << GetParam();
    }
  }
  // Ours: 40/40 measured. KDL's rates depend on the time caps and the
  // machine's load (kdl-nr-jl 32/40 idle-ish, 20/40 under a benchmark;
  // kdl-lma 17 and 5/40: it knows no limits), so for them the test is the
  // FK guard above on what they did solve; their rates are bench-ik figures.
  const bool kdl = GetParam().rfind("kdl-", 0) == 0;
  EXPECT_GE(solved, kdl ? 1 : static_cast<int>(0.9 * count)) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Solvers, ModelFreeTest,
                         ::testing::Values("bounded-lm", "newton", "slsqp", "kdl-nr-jl", "kdl-lma"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& c : n) c = c == '-' ? '_' : c;
                           return n;
                         });

// LocalIk promises thread-safe runs: four threads sharing one instance of
// each local method (KDL's keep state inside), started together and
// repeating their runs so that they overlap, give the serial results bit
// for bit. The starts lie 0.1 rad off each target's configuration, so that
// kdl-nr-jl converges long before its time cap (1 s) and its runs, too,
// depend on nothing but their inputs.
TEST_P(ModelFreeTest, ConcurrentRunsOnOneInstanceGiveTheSerialResults) {
  const auto arm = robot("panda");
  const auto local = make_model_free_ik(GetParam(), arm, 1e-6, 1.0);
  Rng rng(8);
  const int count = 16, threads = 4, rounds = 25;
  std::vector<Eigen::VectorXd> targets, starts;
  for (int i = 0; i < count; ++i) {
    const Eigen::VectorXd truth = uniform_within(*arm, rng);
    targets.push_back(arm->forward(truth));
    Eigen::VectorXd start = truth;
    for (int j = 0; j < arm->dof(); ++j) start[j] += 0.1 * rng.normal();
    starts.push_back(start);
  }
  std::vector<Eigen::VectorXd> serial(count, Eigen::VectorXd(7));
  int converged = 0;
  for (int i = 0; i < count; ++i) {
    const LocalRun run = local->run(targets[i].data(), starts[i].data(), serial[i].data());
    converged += run.termination == RefineTermination::kReachedTolerance;
  }
  if (GetParam() == "kdl-nr-jl") {
    ASSERT_EQ(converged, count) << "a run hit its time cap";
  }
  std::vector<int> mismatches(threads, 0);
  std::atomic<int> ready{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      ++ready;
      while (ready.load() < threads) {
      }
      Eigen::VectorXd theta(7);
      for (int round = 0; round < rounds; ++round) {
        for (int i = t; i < count; i += threads) {
          local->run(targets[i].data(), starts[i].data(), theta.data());
          mismatches[t] += theta != serial[i];
        }
      }
    });
  }
  for (auto& th : pool) th.join();
  for (int t = 0; t < threads; ++t) EXPECT_EQ(mismatches[t], 0) << GetParam() << " thread " << t;
}

TEST(SpatialSolvers, PositionOnlyTaskSolvesPositions) {
  const auto arm = robot("panda", PoseTask::kPosition);
  ASSERT_EQ(arm->error_dim(), 3);
  const auto local = make_model_free_ik("bounded-lm", arm, 1e-6, 5e-3);
  Rng rng(4);
  for (int i = 0; i < 20; ++i) {
    const Eigen::VectorXd target = arm->forward(uniform_within(*arm, rng));
    const Solutions s = solve_with_restarts(*local, target, RestartOptions());
    ASSERT_EQ(s.num_converged(), 1);
    EXPECT_LE((arm->forward(s.solutions[0].joints) - target).norm(), 1e-6);
  }
}

TEST(SpatialSolvers, UnreachableTargetIsNotConvergedWithItsBestError) {
  const auto arm = robot("panda");
  Eigen::VectorXd target(7);
  target << 3.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0;  // 3 m away: Panda reaches ~1.2 m
  for (const std::string& name : model_free_ik_names()) {
    const auto local = make_model_free_ik(name, arm, 1e-6, 2e-3);
    RestartOptions o;
    o.time_cap = 5e-3;
    const Solutions s = solve_with_restarts(*local, target, o);
    ASSERT_EQ(s.size(), 1) << name;
    EXPECT_FALSE(s.solutions[0].converged) << name;
    EXPECT_TRUE(std::isfinite(s.solutions[0].error)) << name;
    EXPECT_GT(s.solutions[0].error, 1.5) << name;
    EXPECT_TRUE(within_robot_limits(*arm, s.solutions[0].joints.data())) << name;
  }
}

TEST(SpatialSolvers, UnknownSolverAndPlanarKdlAreRefusedNamingThem) {
  const auto arm = robot("panda");
  EXPECT_THROW(make_model_free_ik("trac-ik", arm, 1e-6, 5e-3), std::invalid_argument);
  auto planar = std::make_shared<PlanarChain>(paper_arm(4));
  EXPECT_THROW(make_model_free_ik("kdl-lma", planar, 1e-6, 5e-3), std::invalid_argument);
  EXPECT_THROW(make_model_free_ik("kdl-nr-jl", robot("panda", PoseTask::kPosition), 1e-6, 5e-3),
               std::invalid_argument);
}

}  // namespace
}  // namespace innik
