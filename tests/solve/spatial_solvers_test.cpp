// The solvers on the shipped spatial arms: bounded refinement on the 6-D
// pose error within the joint limits, and every model-free solver's
// solutions checked against forward kinematics.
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

namespace innik {
namespace {

std::shared_ptr<const SpatialChain> robot(const std::string& name,
                                          PoseTask task = PoseTask::kFull) {
  UrdfOptions o;
  o.task = task;
  return load_urdf(std::string(INNIK_SOURCE_DIR) + "/robots/" + name + ".urdf", o);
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
// each local method (KDL's keep state inside) give the serial results.
TEST_P(ModelFreeTest, ConcurrentRunsOnOneInstanceGiveTheSerialResults) {
  const auto arm = robot("panda");
  const auto local = make_model_free_ik(GetParam(), arm, 1e-6, 5e-3);
  Rng rng(8);
  const int count = 16;
  std::vector<Eigen::VectorXd> targets, starts;
  for (int i = 0; i < count; ++i) {
    targets.push_back(arm->forward(uniform_within(*arm, rng)));
    starts.push_back(uniform_within(*arm, rng));
  }
  std::vector<Eigen::VectorXd> serial(count, Eigen::VectorXd(7)), parallel = serial;
  for (int i = 0; i < count; ++i) {
    local->run(targets[i].data(), starts[i].data(), serial[i].data());
  }
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = t; i < count; i += 4) {
        local->run(targets[i].data(), starts[i].data(), parallel[i].data());
      }
    });
  }
  for (auto& th : threads) th.join();
  if (GetParam() == "kdl-nr-jl") return;  // its own time cap makes runs differ
  for (int i = 0; i < count; ++i) EXPECT_EQ(serial[i], parallel[i]) << GetParam() << " " << i;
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
