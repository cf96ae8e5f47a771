#include "innik/solve/newton.hpp"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "innik/core/random.hpp"
#include "innik/robot/kinematics.hpp"
#include "innik/robot/prior.hpp"

// Counts heap allocations, for the no-allocation test of iterate(). The
// replacement covers the whole test binary; only differences are read.
// noinline: inlined into callers, GCC 12 takes new/delete's malloc/free for
// a mismatched pair (-Wmismatched-new-delete).
std::atomic<long> g_allocations{0};

__attribute__((noinline)) void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
__attribute__((noinline)) void operator delete(void* p) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace innik {
namespace {

using ::testing::HasSubstr;

std::shared_ptr<const Robot> arm(int dof) { return std::make_shared<PlanarChain>(paper_arm(dof)); }

// count reachable targets pose = fk(θ), θ ~ prior, from a fixed seed.
std::vector<Eigen::VectorXd> reachable_poses(const Robot& robot, const JointPrior& prior, int count,
                                             std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Eigen::VectorXd> poses;
  Eigen::VectorXd theta(robot.dof());
  for (int i = 0; i < count; ++i) {
    prior.sample(rng, theta.data());
    poses.push_back(robot.forward(theta));
  }
  return poses;
}

double fk_error(const Robot& robot, const Eigen::VectorXd& theta, const Eigen::VectorXd& pose) {
  return (robot.forward(theta) - pose).norm();
}

// Everything but the timings, which differ run to run.
void expect_same(const Solutions& a, const Solutions& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.pose, b.pose);
  for (int i = 0; i < a.size(); ++i) {
    const Solution& x = a.solutions[i];
    const Solution& y = b.solutions[i];
    EXPECT_EQ(x.seed, y.seed) << i;
    EXPECT_EQ(x.joints, y.joints) << i;
    EXPECT_EQ(x.seed_error, y.seed_error) << i;
    EXPECT_EQ(x.error, y.error) << i;
    EXPECT_EQ(x.iterations, y.iterations) << i;
    EXPECT_EQ(x.converged, y.converged) << i;
  }
}

template <typename Call>
void expect_invalid_argument(Call&& call, const char* name) {
  try {
    call();
    ADD_FAILURE() << name << ": no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr(name));
  }
}

class NewtonArmTest : public ::testing::TestWithParam<int> {};

// The statistical test with a hard guard. Measured with the default options
// (k = 1, one random start per pose): 1000/1000 converge for 4, 5 and 6
// joints, 7.6–7.8 steps on average, at most 28; the 99 % threshold leaves
// room for other compilers' rounding to send a few starts elsewhere.
TEST_P(NewtonArmTest, ConvergesOnReachablePoses) {
  const int dof = GetParam();
  const auto robot = arm(dof);
  const JointPrior prior = JointPrior::paper(dof);
  const NewtonRaphsonSolver solver(robot, prior);
  int converged = 0;
  for (const Eigen::VectorXd& pose : reachable_poses(*robot, prior, 1000, 500 + dof)) {
    const Solutions out = solver.solve(pose, 1);
    ASSERT_EQ(out.size(), 1);
    EXPECT_EQ(out.pose, pose);
    EXPECT_GE(out.seconds, 0);
    const Solution& s = out.solutions[0];
    ASSERT_EQ(s.seed.size(), dof);
    ASSERT_EQ(s.joints.size(), dof);
    EXPECT_TRUE(s.joints.allFinite());
    EXPECT_NEAR(s.seed_error, fk_error(*robot, s.seed, pose), 1e-15);
    EXPECT_NEAR(s.error, fk_error(*robot, s.joints, pose), 1e-15);
    EXPECT_GE(s.iterations, 0);
    EXPECT_LE(s.iterations, solver.options().max_iterations);
    EXPECT_GE(s.seconds, 0);
    if (s.converged) {
      ++converged;
      EXPECT_LE(fk_error(*robot, s.joints, pose), solver.options().tolerance);
    }
  }
  EXPECT_GE(converged, 990);
}

// Starts on the solution set: already converged, zero steps.
TEST_P(NewtonArmTest, IterateFromAnExactSolutionTakesNoStep) {
  const int dof = GetParam();
  const auto robot = arm(dof);
  const NewtonRaphsonSolver solver(robot, JointPrior::paper(dof));
  Rng rng(4);
  Eigen::VectorXd theta(dof), out(dof);
  for (int i = 0; i < 20; ++i) {
    JointPrior::paper(dof).sample(rng, theta.data());
    const Eigen::VectorXd pose = robot->forward(theta);
    const NewtonRun run = solver.iterate(pose.data(), theta.data(), out.data());
    EXPECT_EQ(run.iterations, 0);
    EXPECT_EQ(out, theta);
    EXPECT_EQ(run.error, run.start_error);
  }
}

INSTANTIATE_TEST_SUITE_P(Arms, NewtonArmTest, ::testing::Values(4, 5, 6),
                         [](const auto& info) { return std::to_string(info.param) + "dof"; });

TEST(Newton, SameSeedGivesSameSolutionsBitForBit) {
  const auto robot = arm(5);
  const JointPrior prior = JointPrior::paper(5);
  NewtonOptions options;
  options.seed = 1234;
  const NewtonRaphsonSolver a(robot, prior, options), b(robot, prior, options);
  for (const Eigen::VectorXd& pose : reachable_poses(*robot, prior, 20, 9)) {
    const Solutions first = a.solve(pose, 8);
    expect_same(first, b.solve(pose, 8));
    expect_same(first, a.solve(pose, 8));  // no state carried between calls
  }
}

TEST(Newton, FirstSolutionsDoNotDependOnK) {
  const auto robot = arm(4);
  const JointPrior prior = JointPrior::paper(4);
  const NewtonRaphsonSolver solver(robot, prior);
  const Eigen::VectorXd pose = reachable_poses(*robot, prior, 1, 2)[0];
  Solutions few = solver.solve(pose, 3);
  Solutions many = solver.solve(pose, 10);
  many.solutions.resize(3);
  expect_same(few, many);
}

TEST(Newton, DifferentSeedsGiveDifferentStarts) {
  const auto robot = arm(6);
  const JointPrior prior = JointPrior::paper(6);
  NewtonOptions options;
  options.seed = 1;
  const NewtonRaphsonSolver one(robot, prior, options);
  options.seed = 2;
  const NewtonRaphsonSolver two(robot, prior, options);
  for (const Eigen::VectorXd& pose : reachable_poses(*robot, prior, 10, 3)) {
    const Solutions a = one.solve(pose, 4), b = two.solve(pose, 4);
    for (int i = 0; i < 4; ++i) {
      EXPECT_NE(a.solutions[i].seed, b.solutions[i].seed);
      EXPECT_NE(a.solutions[i].joints, b.solutions[i].joints);
    }
  }
}

TEST(Newton, DifferentPosesGetIndependentStarts) {
  const auto robot = arm(4);
  const JointPrior prior = JointPrior::paper(4);
  const NewtonRaphsonSolver solver(robot, prior);
  const auto poses = reachable_poses(*robot, prior, 2, 6);
  EXPECT_NE(solver.solve(poses[0], 1).solutions[0].seed,
            solver.solve(poses[1], 1).solutions[0].seed);
  // -0.0 and 0.0 are one target.
  Eigen::VectorXd plus(2), minus(2);
  plus << 1.0, 0.0;
  minus << 1.0, -0.0;
  expect_same(solver.solve(plus, 3), solver.solve(minus, 3));
}

// k random starts reach k different points of the solution set (the
// baseline's diversity). Measured: 100 % of the 190 pairs > 1e-3 apart for
// each of the 10 poses, on 4, 5 and 6 joints.
TEST(Newton, SolutionsOfOnePoseAreDistinct) {
  for (int dof : {4, 5, 6}) {
    const auto robot = arm(dof);
    const JointPrior prior = JointPrior::paper(dof);
    const NewtonRaphsonSolver solver(robot, prior);
    for (const Eigen::VectorXd& pose : reachable_poses(*robot, prior, 10, 21)) {
      const Solutions out = solver.solve(pose, 20);
      int pairs = 0, distinct = 0;
      for (int i = 0; i < out.size(); ++i) {
        EXPECT_TRUE(out.solutions[i].converged);
        for (int j = i + 1; j < out.size(); ++j) {
          ++pairs;
          distinct += (out.solutions[i].joints - out.solutions[j].joints).norm() > 1e-3;
        }
      }
      EXPECT_GE(distinct, 0.9 * pairs) << dof << " joints";
    }
  }
}

TEST(Newton, OutOfReachIsFlaggedWithFiniteValues) {
  const auto robot = arm(4);
  const NewtonRaphsonSolver solver(robot, JointPrior::paper(4));
  Eigen::VectorXd pose(2);
  pose << 10.0, 0.0;
  const Solutions out = solver.solve(pose, 10);
  EXPECT_EQ(out.num_converged(), 0);
  for (const Solution& s : out.solutions) {
    EXPECT_FALSE(s.converged);
    EXPECT_TRUE(s.joints.allFinite());
    EXPECT_TRUE(std::isfinite(s.error));
    EXPECT_GE(s.error, 10.0 - robot->reach() - 1e-12);
    EXPECT_EQ(s.iterations, solver.options().max_iterations);
  }
}

TEST(Newton, LimitsAreRespected) {
  const int dof = 5;
  const auto robot = arm(dof);
  const JointPrior limits(Eigen::VectorXd::Zero(dof), Eigen::VectorXd::Constant(dof, 0.5),
                          Eigen::VectorXd::Constant(dof, -0.6),
                          Eigen::VectorXd::Constant(dof, 0.8));
  const NewtonRaphsonSolver solver(robot, limits);
  int converged = 0, total = 0;
  for (const Eigen::VectorXd& pose : reachable_poses(*robot, limits, 200, 13)) {
    for (const Solution& s : solver.solve(pose, 2).solutions) {
      ++total;
      EXPECT_TRUE(limits.within_limits(s.seed.data()));
      EXPECT_TRUE(limits.within_limits(s.joints.data()));
      if (s.converged) {
        ++converged;
        EXPECT_LE(fk_error(*robot, s.joints, pose), solver.options().tolerance);
      }
    }
  }
  // Clamping is a crude way to honour limits (a start can end pinned on a
  // bound short of the target); measured 362/400 = 90.5 % converge.
  EXPECT_GE(converged, 0.8 * total);
}

TEST(Newton, ConcurrentSolvesEqualSerialOnes) {
  const auto robot = arm(6);
  const JointPrior prior = JointPrior::paper(6);
  const NewtonRaphsonSolver solver(robot, prior);
  const auto poses = reachable_poses(*robot, prior, 40, 17);
  std::vector<Solutions> serial;
  for (const auto& pose : poses) serial.push_back(solver.solve(pose, 5));

  constexpr int kThreads = 4;
  std::vector<std::vector<Solutions>> parallel(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      // Every thread solves every pose, in a different order.
      for (std::size_t i = 0; i < poses.size(); ++i) {
        const std::size_t p = (i + t * 10) % poses.size();
        parallel[t].push_back(solver.solve(poses[p], 5));
      }
    });
  }
  for (auto& thread : threads) thread.join();
  for (int t = 0; t < kThreads; ++t) {
    for (std::size_t i = 0; i < poses.size(); ++i) {
      expect_same(parallel[t][i], serial[(i + t * 10) % poses.size()]);
    }
  }
}

TEST(Newton, IterateMayWorkInPlace) {
  const auto robot = arm(4);
  const JointPrior prior = JointPrior::paper(4);
  const NewtonRaphsonSolver solver(robot, prior);
  const Eigen::VectorXd pose = reachable_poses(*robot, prior, 1, 8)[0];
  Eigen::VectorXd start(4), separate(4);
  start << 0.3, -0.2, 0.5, 0.1;
  const NewtonRun a = solver.iterate(pose.data(), start.data(), separate.data());
  Eigen::VectorXd in_place = start;
  const NewtonRun b = solver.iterate(pose.data(), in_place.data(), in_place.data());
  EXPECT_EQ(separate, in_place);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_LE(a.error, solver.options().tolerance);
}

TEST(Newton, IterateDoesNotAllocate) {
  const auto robot = arm(6);
  const JointPrior prior = JointPrior::paper(6);
  const NewtonRaphsonSolver solver(robot, prior);
  const Eigen::VectorXd pose = reachable_poses(*robot, prior, 1, 12)[0];
  Eigen::VectorXd start(6), theta(6);
  Rng rng(12);
  const long before = g_allocations.load();
  for (int i = 0; i < 100; ++i) {
    prior.sample(rng, start.data());
    solver.iterate(pose.data(), start.data(), theta.data());
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  solver.solve(pose, 1);  // the counter counts: solve() allocates its result
  EXPECT_GT(g_allocations.load() - before, 0);
}

// One step is the damped least-squares update of newton.hpp, written here
// with Eigen: θ1 = θ0 + Jᵀ (J Jᵀ + λ² I)⁻¹ (x* − f(θ0)).
TEST(Newton, OneStepIsTheDampedLeastSquaresUpdate) {
  const auto robot = arm(5);
  NewtonOptions options;
  options.max_iterations = 1;
  options.damping = 0.05;
  options.max_step = 10;  // no clamping in this check
  const NewtonRaphsonSolver solver(robot, JointPrior::paper(5), options);
  Eigen::VectorXd start(5), theta(5), pose(2);
  start << 0.1, 0.4, -0.2, 0.3, 0.5;
  pose << 1.2, 1.1;
  const Eigen::MatrixXd J = robot->jacobian(start);
  const Eigen::Vector2d e = pose - robot->forward(start);
  const Eigen::Matrix2d A =
      J * J.transpose() + options.damping * options.damping * Eigen::Matrix2d::Identity();
  const Eigen::VectorXd expected = start + J.transpose() * A.ldlt().solve(e);
  const NewtonRun run = solver.iterate(pose.data(), start.data(), theta.data());
  EXPECT_EQ(run.iterations, 1);
  EXPECT_LT((theta - expected).norm(), 1e-12);
  EXPECT_NEAR(run.error, (robot->forward(theta) - pose).norm(), 1e-15);
}

TEST(Newton, StepNormIsClamped) {
  const auto robot = arm(4);
  NewtonOptions options;
  options.max_iterations = 1;
  options.max_step = 0.05;
  const NewtonRaphsonSolver solver(robot, JointPrior::paper(4), options);
  Eigen::VectorXd start = Eigen::VectorXd::Zero(4), theta(4), pose(2);
  start << 0.0, 0.3, 0.3, 0.3;
  pose << -1.0, 1.0;  // far from fk(start): the raw step is long
  solver.iterate(pose.data(), start.data(), theta.data());
  EXPECT_NEAR((theta - start).norm(), 0.05, 1e-12);
}

TEST(Newton, BadPoseThrowsNamingPose) {
  const auto robot = arm(4);
  const NewtonRaphsonSolver solver(robot, JointPrior::paper(4));
  expect_invalid_argument([&] { solver.solve(Eigen::VectorXd::Zero(3), 1); }, "pose");
  expect_invalid_argument([&] { solver.solve(Eigen::VectorXd(), 1); }, "pose");
  Eigen::VectorXd pose(2);
  pose << 1.0, std::numeric_limits<double>::quiet_NaN();
  expect_invalid_argument([&] { solver.solve(pose, 1); }, "pose");
  pose << std::numeric_limits<double>::infinity(), 1.0;
  expect_invalid_argument([&] { solver.solve(pose, 1); }, "pose");
}

TEST(Newton, BadKThrowsNamingK) {
  const auto robot = arm(4);
  const NewtonRaphsonSolver solver(robot, JointPrior::paper(4));
  Eigen::VectorXd pose(2);
  pose << 1.0, 1.0;
  for (int k : {0, -1, kMaxSolutions + 1}) {
    expect_invalid_argument([&] { solver.solve(pose, k); }, "k:");
  }
  EXPECT_EQ(solver.solve(pose, 1).size(), 1);
}

TEST(Newton, ConstructorChecksItsArguments) {
  expect_invalid_argument([] { NewtonRaphsonSolver solver(arm(4), JointPrior::paper(5)); },
                          "prior");
  expect_invalid_argument([] { NewtonRaphsonSolver solver(nullptr, JointPrior::paper(4)); },
                          "robot");
  expect_invalid_argument([] { NewtonRaphsonSolver solver(arm(65), JointPrior::paper(65)); },
                          "robot");
  struct Bad {
    const char* field;
    void (*apply)(NewtonOptions&);
  };
  const Bad bad[] = {
      {"damping", [](NewtonOptions& o) { o.damping = 0; }},
      {"damping", [](NewtonOptions& o) { o.damping = std::numeric_limits<double>::quiet_NaN(); }},
      {"tolerance", [](NewtonOptions& o) { o.tolerance = -1; }},
      {"max_iterations", [](NewtonOptions& o) { o.max_iterations = -1; }},
      {"max_step", [](NewtonOptions& o) { o.max_step = 0; }},
  };
  for (const Bad& b : bad) {
    NewtonOptions options;
    b.apply(options);
    std::string why;
    EXPECT_FALSE(options.is_valid(&why)) << b.field;
    EXPECT_THAT(why, HasSubstr(b.field));
    expect_invalid_argument(
        [&] { NewtonRaphsonSolver solver(arm(4), JointPrior::paper(4), options); }, b.field);
  }
  EXPECT_TRUE(NewtonOptions().is_valid(nullptr));
}

}  // namespace
}  // namespace innik
