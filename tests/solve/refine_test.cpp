#include "innik/solve/refine.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "innik/core/random.hpp"
#include "innik/robot/kinematics.hpp"
#include "innik/robot/prior.hpp"

namespace innik {
namespace {

using ::testing::HasSubstr;

// A reachable IK problem: pose = fk(truth), truth ~ prior, and a seed near
// the truth (what a trained INN hands to refinement).
struct Case {
  std::vector<double> truth, seed;
  double pose[2];
};

std::vector<Case> make_cases(const Robot& robot, const JointPrior& prior, int count,
                             std::uint64_t seed, double noise = 0.3) {
  Rng rng(seed);
  std::vector<Case> cases(static_cast<std::size_t>(count));
  const int n = robot.dof();
  for (Case& c : cases) {
    c.truth.resize(n);
    c.seed.resize(n);
    prior.sample(rng, c.truth.data());
    robot.evaluate(c.truth.data(), c.pose, nullptr);
    for (int j = 0; j < n; ++j) c.seed[j] = c.truth[j] + noise * rng.normal();
  }
  return cases;
}

double fk_error(const Robot& robot, const std::vector<double>& theta, const double* pose) {
  double f[2];
  robot.evaluate(theta.data(), f, nullptr);
  return std::hypot(f[0] - pose[0], f[1] - pose[1]);
}

double distance(const std::vector<double>& a, const std::vector<double>& b) {
  double sum = 0.0;
  for (std::size_t j = 0; j < a.size(); ++j) {
    sum += (a[j] - b[j]) * (a[j] - b[j]);
  }
  return std::sqrt(sum);
}

bool all_finite(const std::vector<double>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

RefineOptions with_backend(RefineBackend backend) {
  RefineOptions options;
  options.backend = backend;
  return options;
}

class RefineTest : public ::testing::TestWithParam<std::tuple<RefineBackend, int>> {
 protected:
  RefineBackend backend() const { return std::get<0>(GetParam()); }
  int dof() const { return std::get<1>(GetParam()); }
};

// The statistical test with a hard guard: over 1000 fixed-seed reachable
// poses, at least 99.9 % converge, and every solution reported converged
// reaches its target when FK is recomputed here. Measured: 1000/1000 for
// both backends and 4, 5, 6 joints (worst error 4e-11 tiny, 1e-12 ceres).
TEST_P(RefineTest, ConvergesOnReachablePoses) {
  const PlanarChain arm = paper_arm(dof());
  const JointPrior prior = JointPrior::paper(dof());
  const RefineOptions options = with_backend(backend());
  int converged = 0;
  for (const Case& c : make_cases(arm, prior, 1000, 100 + dof())) {
    std::vector<double> out(dof());
    const RefineSummary s = refine(arm, nullptr, c.pose, c.seed.data(), out.data(), options);
    EXPECT_EQ(s.backend, backend());
    EXPECT_NEAR(s.initial_error, fk_error(arm, c.seed, c.pose), 1e-15);
    EXPECT_GE(s.iterations, 0);
    EXPECT_LE(s.iterations, options.max_iterations);
    EXPECT_TRUE(s.within_limits);
    ASSERT_TRUE(all_finite(out));
    if (s.converged) {
      ++converged;
      const double error = fk_error(arm, out, c.pose);
      EXPECT_LE(error, options.tolerance) << s.brief_report();
      EXPECT_NEAR(s.final_error, error, 1e-15);
    }
  }
  EXPECT_GE(converged, 999);
}

TEST_P(RefineTest, ExactSolutionIsReturnedUnchanged) {
  const PlanarChain arm = paper_arm(dof());
  const JointPrior prior = JointPrior::paper(dof());
  for (double pull : {0.0, 0.1}) {
    RefineOptions options = with_backend(backend());
    options.seed_pull = pull;
    for (const Case& c : make_cases(arm, prior, 50, 7)) {
      std::vector<double> out(dof());
      const RefineSummary s = refine(arm, nullptr, c.pose, c.truth.data(), out.data(), options);
      EXPECT_TRUE(s.converged) << s.brief_report();
      EXPECT_LE(s.iterations, 1) << s.brief_report();
      for (int j = 0; j < dof(); ++j) EXPECT_NEAR(out[j], c.truth[j], 1e-12);
    }
  }
}

// Measured mean distance seed -> solution (pull 0 vs 0.1), both backends:
// 0.447 vs 0.394 (4 joints), 0.628 vs 0.448 (5), 0.552 vs 0.399 (6); all
// 200 converge in both cases.
TEST_P(RefineTest, SeedPullKeepsSolutionsNearTheirSeeds) {
  const PlanarChain arm = paper_arm(dof());
  const JointPrior prior = JointPrior::paper(dof());
  const std::vector<Case> cases = make_cases(arm, prior, 200, 31);
  double mean_distance[2] = {0, 0};
  int converged[2] = {0, 0};
  const double pulls[2] = {0.0, 0.1};
  for (int p = 0; p < 2; ++p) {
    RefineOptions options = with_backend(backend());
    options.seed_pull = pulls[p];
    for (const Case& c : cases) {
      std::vector<double> out(dof());
      const RefineSummary s = refine(arm, nullptr, c.pose, c.seed.data(), out.data(), options);
      if (s.converged) {
        ++converged[p];
        EXPECT_LE(fk_error(arm, out, c.pose), options.tolerance);
      }
      mean_distance[p] += distance(out, c.seed) / cases.size();
    }
  }
  EXPECT_GE(converged[1], 199);
  EXPECT_LT(mean_distance[1], 0.95 * mean_distance[0]);
}

// A target beyond reach: the arm stretches towards it. Convergence onto the
// stretched arm is linear (see refine.hpp), so the closeness check gets 300
// iterations; measured worst excess over |pose| − reach with 300: 2e-13
// (4 joints, 200 prior seeds), with the default 100: 8e-5.
TEST_P(RefineTest, OutOfReachStretchesTowardsTarget) {
  const PlanarChain arm = paper_arm(dof());
  const JointPrior prior = JointPrior::paper(dof());
  const double pose[2] = {10.0, 0.0};
  const double closest = 10.0 - arm.reach();
  Rng rng(3);
  for (int i = 0; i < 20; ++i) {
    std::vector<double> seed(dof()), out(dof());
    prior.sample(rng, seed.data());
    for (int max_iterations : {100, 300}) {
      RefineOptions options = with_backend(backend());
      options.max_iterations = max_iterations;
      const RefineSummary s = refine(arm, nullptr, pose, seed.data(), out.data(), options);
      EXPECT_FALSE(s.converged);
      ASSERT_TRUE(all_finite(out));
      EXPECT_GE(s.final_error, closest - 1e-12);
      EXPECT_LE(s.final_error, s.initial_error);
      EXPECT_NEAR(s.final_error, fk_error(arm, out, pose), 1e-12);
      if (dof() == 4 && max_iterations == 300) {
        EXPECT_NEAR(s.final_error, closest, 1e-6) << s.brief_report();
      }
    }
  }
}

// A target on the boundary of reach is a singular solution (only the
// stretched arm reaches it), so convergence is slow; measured worst error
// over 100 prior seeds on the 4-joint arm: 9e-9 (half converge to 1e-9).
TEST_P(RefineTest, TargetAtBoundaryOfReach) {
  const PlanarChain arm = paper_arm(dof());
  const JointPrior prior = JointPrior::paper(dof());
  const double pose[2] = {arm.reach(), 0.0};
  Rng rng(11);
  for (int i = 0; i < 20; ++i) {
    std::vector<double> seed(dof()), out(dof());
    prior.sample(rng, seed.data());
    const RefineSummary s =
        refine(arm, nullptr, pose, seed.data(), out.data(), with_backend(backend()));
    ASSERT_TRUE(all_finite(out));
    EXPECT_LE(s.final_error, s.initial_error);
    if (s.converged) {
      EXPECT_LE(fk_error(arm, out, pose), 1e-9);
    }
    if (dof() == 4) {
      EXPECT_LT(s.final_error, 1e-6) << s.brief_report();
    }
  }
}

// Exactly at full reach from seeds near the (singular) stretched solution,
// as a trained INN gives them: convergence is linear there, so a stopping
// rule on the absolute cost change ended TinySolver at error 6.6e-9, 0/10
// converged (issue 17, case 10). Both backends must reach the tolerance
// with 4 and 5 joints. With 6 the approach is slower still: within the 100
// iterations measured 7/20 (tiny) and 12/20 (ceres) converged, the rest
// ended between 1e-9 and 4e-8 (a known limit, docs/reliability.md).
TEST_P(RefineTest, FullReachFromNearbySeedsConverges) {
  const PlanarChain arm = paper_arm(dof());
  const double pose[2] = {arm.reach(), 0.0};
  Rng rng(17);
  for (int i = 0; i < 20; ++i) {
    std::vector<double> seed(dof()), out(dof());
    for (double& v : seed) v = 0.2 * rng.normal();
    const RefineSummary s =
        refine(arm, nullptr, pose, seed.data(), out.data(), with_backend(backend()));
    if (dof() <= 5) {
      EXPECT_TRUE(s.converged) << s.brief_report();
      EXPECT_LE(fk_error(arm, out, pose), 1e-9);
    } else {
      EXPECT_LT(fk_error(arm, out, pose), 1e-7) << s.brief_report();
    }
  }
}

// Seeds at the arm's singular configurations: stretched straight (every
// joint 0, the Jacobian has rank 1) and folded back (alternating π, where
// the links overlap). Refinement must stay finite, never end worse than it
// started, and reach interior targets from both.
TEST_P(RefineTest, SingularSeedsStayFiniteAndConverge) {
  const PlanarChain arm = paper_arm(dof());
  const double pi = std::acos(-1.0);
  std::vector<double> straight(dof(), 0.0), folded(dof(), 0.0);
  for (int j = 1; j < dof(); j += 2) folded[j] = pi;
  const double targets[][2] = {{1.2, 0.6}, {-0.4, 0.9}, {0.8, -0.1}};
  for (const auto& seed : {straight, folded}) {
    for (const auto& pose : targets) {
      std::vector<double> out(dof());
      const RefineSummary s =
          refine(arm, nullptr, pose, seed.data(), out.data(), with_backend(backend()));
      SCOPED_TRACE(s.brief_report());
      ASSERT_TRUE(all_finite(out));
      EXPECT_TRUE(std::isfinite(s.final_error));
      EXPECT_LE(s.final_error, s.initial_error);
      EXPECT_TRUE(s.converged);
      EXPECT_LE(fk_error(arm, out, pose), 1e-9);
    }
  }
  // The straight seed aimed at the stretched pose itself: already exact.
  const double tip[2] = {arm.reach(), 0.0};
  std::vector<double> out(dof());
  const RefineSummary s =
      refine(arm, nullptr, tip, straight.data(), out.data(), with_backend(backend()));
  EXPECT_TRUE(s.converged) << s.brief_report();
  EXPECT_EQ(out, straight);
}

// Targets exactly on the boundary of reach and just beyond it, from a
// straight seed (singular) and from a folded one: finite, and the boundary
// target reached; beyond it the arm ends stretched at the closest point.
TEST_P(RefineTest, BoundaryTargetsFromSingularSeeds) {
  const PlanarChain arm = paper_arm(dof());
  const double pi = std::acos(-1.0);
  std::vector<double> straight_up(dof(), 0.0), folded(dof(), 0.0);
  straight_up[0] = pi / 2;  // stretched along y, the targets elsewhere
  for (int j = 1; j < dof(); j += 2) folded[j] = pi;
  const double r = arm.reach();
  const double on_boundary[2] = {r / std::sqrt(2.0), r / std::sqrt(2.0)};
  const double beyond[2] = {r * (1 + 1e-9), 0.0};
  std::vector<double> out(dof());
  for (const auto& seed : {straight_up, folded}) {
    const RefineSummary s =
        refine(arm, nullptr, on_boundary, seed.data(), out.data(), with_backend(backend()));
    ASSERT_TRUE(all_finite(out)) << s.brief_report();
    EXPECT_LE(s.final_error, s.initial_error);
    EXPECT_LT(s.final_error, 1e-4) << s.brief_report();
    // The target is reachable (exactly at full reach): reached means
    // converged. With 6 joints the convergence onto the stretched arm is
    // linear and 100 iterations end short of 1e-9 from these seeds (refine.hpp:
    // a documented limit; measured 1.8e-6 on both backends), so 6 joints keep
    // only the bound above.
    if (dof() < 6) {
      EXPECT_TRUE(s.converged) << s.brief_report();
    }
  }
  RefineSummary s =
      refine(arm, nullptr, beyond, straight_up.data(), out.data(), with_backend(backend()));
  ASSERT_TRUE(all_finite(out)) << s.brief_report();
  EXPECT_FALSE(s.converged);
  EXPECT_GE(s.final_error, r * 1e-9 - 1e-12);
  EXPECT_LT(s.final_error, 1e-4) << s.brief_report();
  // The folded arm lies along the x axis, like this target: every Jacobian
  // column is perpendicular to the residual, so the gradient of |fk - x|^2
  // is exactly zero and a local method cannot leave the seed (measured: 0 or
  // 1 iterations, error unchanged, both backends). It must stay finite.
  s = refine(arm, nullptr, beyond, folded.data(), out.data(), with_backend(backend()));
  ASSERT_TRUE(all_finite(out)) << s.brief_report();
  EXPECT_TRUE(std::isfinite(s.final_error));
  EXPECT_LE(s.final_error, s.initial_error);
  EXPECT_FALSE(s.converged);
}

// With limits the bounded solver runs whatever the backend option says, and
// no solution leaves the limits. Converged share measured: 94.2 % (4
// joints), 96.2 % (5), 98.4 % (6); the rest end on a bound short of the
// target (local minima the bounds create) or hit max_iterations while
// crawling along a bound.
TEST_P(RefineTest, LimitsAreRespected) {
  const PlanarChain arm = paper_arm(dof());
  const int n = dof();
  const JointPrior limits(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Constant(n, 0.5),
                          Eigen::VectorXd::Constant(n, -0.6), Eigen::VectorXd::Constant(n, 0.8));
  const RefineOptions options = with_backend(backend());
  int converged = 0;
  const std::vector<Case> cases = make_cases(arm, limits, 500, 77);
  for (const Case& c : cases) {
    std::vector<double> out(n);
    const RefineSummary s = refine(arm, &limits, c.pose, c.seed.data(), out.data(), options);
    EXPECT_EQ(s.backend, RefineBackend::kCeresSolve);
    ASSERT_TRUE(all_finite(out));
    for (int j = 0; j < n; ++j) {
      EXPECT_GE(out[j], -0.6);
      EXPECT_LE(out[j], 0.8);
    }
    EXPECT_TRUE(s.within_limits);
    if (s.converged) {
      ++converged;
      EXPECT_LE(fk_error(arm, out, c.pose), options.tolerance);
    }
  }
  EXPECT_GE(converged, 0.9 * cases.size());
}

INSTANTIATE_TEST_SUITE_P(Backends, RefineTest,
                         ::testing::Combine(::testing::Values(RefineBackend::kTinySolver,
                                                              RefineBackend::kCeresSolve),
                                            ::testing::Values(4, 5, 6)),
                         [](const auto& info) {
                           return std::string(refine_backend_name(std::get<0>(info.param))) +
                                  std::to_string(std::get<1>(info.param)) + "dof";
                         });

// Both backends run the same Levenberg–Marquardt on the same residuals, so
// they land on the same solution. Measured: joints agree within 1.5e-10 on
// 1000/1000 (4, 6 joints) and 999/1000 (5 joints) seeds.
class RefineBackendsTest : public ::testing::TestWithParam<int> {};

TEST_P(RefineBackendsTest, AgreeOnTheSameSeeds) {
  const int dof = GetParam();
  const PlanarChain arm = paper_arm(dof);
  const JointPrior prior = JointPrior::paper(dof);
  const std::vector<Case> cases = make_cases(arm, prior, 300, 5);
  int same_joints = 0;
  for (const Case& c : cases) {
    std::vector<double> tiny(dof), ceres(dof);
    const RefineSummary a = refine(arm, nullptr, c.pose, c.seed.data(), tiny.data(),
                                   with_backend(RefineBackend::kTinySolver));
    const RefineSummary b = refine(arm, nullptr, c.pose, c.seed.data(), ceres.data(),
                                   with_backend(RefineBackend::kCeresSolve));
    ASSERT_TRUE(a.converged && b.converged) << a.brief_report() << " / " << b.brief_report();
    EXPECT_NEAR(a.final_error, b.final_error, 1e-9);
    double fa[2], fb[2];
    arm.evaluate(tiny.data(), fa, nullptr);
    arm.evaluate(ceres.data(), fb, nullptr);
    EXPECT_LE(std::hypot(fa[0] - fb[0], fa[1] - fb[1]), 1e-9);
    same_joints += distance(tiny, ceres) < 1e-6;
  }
  EXPECT_GE(same_joints, 0.98 * cases.size());
}

INSTANTIATE_TEST_SUITE_P(Arms, RefineBackendsTest, ::testing::Values(4, 5, 6),
                         [](const auto& info) { return std::to_string(info.param) + "dof"; });

TEST(RefineLimits, IgnoredLimitsAreOnlyReported) {
  const PlanarChain arm = paper_arm(4);
  const JointPrior limits(Eigen::VectorXd::Zero(4), Eigen::VectorXd::Constant(4, 0.5),
                          Eigen::VectorXd::Constant(4, -0.6), Eigen::VectorXd::Constant(4, 0.8));
  RefineOptions options;
  options.use_limits = false;
  bool saw_outside = false;
  for (const Case& c : make_cases(arm, limits, 200, 8, 0.6)) {
    std::vector<double> out(4);
    const RefineSummary s = refine(arm, &limits, c.pose, c.seed.data(), out.data(), options);
    EXPECT_EQ(s.backend, RefineBackend::kTinySolver);
    EXPECT_EQ(s.within_limits, limits.within_limits(out.data()));
    saw_outside = saw_outside || !s.within_limits;
    if (s.converged) {
      EXPECT_LE(fk_error(arm, out, c.pose), options.tolerance);
    }
  }
  EXPECT_TRUE(saw_outside);  // the limits really were not enforced
}

TEST(RefineLimits, TargetReachableOnlyOutsideLimitsIsNotConverged) {
  const PlanarChain arm = paper_arm(4);
  // Joints limited to [0, 0.1]: the arm cannot point downwards.
  const JointPrior limits(Eigen::VectorXd::Constant(4, 0.05), Eigen::VectorXd::Constant(4, 0.5),
                          Eigen::VectorXd::Zero(4), Eigen::VectorXd::Constant(4, 0.1));
  const double pose[2] = {1.0, -1.5};
  const std::vector<double> seed = {0.05, 0.05, 0.05, 0.05};
  std::vector<double> out(4);
  const RefineSummary s = refine(arm, &limits, pose, seed.data(), out.data(), RefineOptions());
  EXPECT_FALSE(s.converged);
  EXPECT_TRUE(s.within_limits);
  EXPECT_TRUE(limits.within_limits(out.data()));
  EXPECT_GT(s.final_error, 1.0);
}

TEST(RefineLimits, SeedOutsideLimitsIsMovedInside) {
  const PlanarChain arm = paper_arm(4);
  const JointPrior limits(Eigen::VectorXd::Zero(4), Eigen::VectorXd::Constant(4, 0.5),
                          Eigen::VectorXd::Constant(4, -0.5), Eigen::VectorXd::Constant(4, 0.5));
  const std::vector<double> truth = {0.2, -0.3, 0.4, 0.1};
  double pose[2];
  arm.evaluate(truth.data(), pose, nullptr);
  std::vector<double> seed = {3.0, -3.0, 0.0, 0.0}, out(4);
  const RefineSummary s = refine(arm, &limits, pose, seed.data(), out.data(), RefineOptions());
  EXPECT_TRUE(limits.within_limits(out.data())) << s.brief_report();
}

TEST(Refine, OutMayAliasSeed) {
  const PlanarChain arm = paper_arm(5);
  const std::vector<Case> cases = make_cases(arm, JointPrior::paper(5), 10, 2);
  for (RefineBackend backend : {RefineBackend::kTinySolver, RefineBackend::kCeresSolve}) {
    for (double pull : {0.0, 0.1}) {
      RefineOptions options = with_backend(backend);
      options.seed_pull = pull;
      for (const Case& c : cases) {
        std::vector<double> separate(5), in_place = c.seed;
        refine(arm, nullptr, c.pose, c.seed.data(), separate.data(), options);
        refine(arm, nullptr, c.pose, in_place.data(), in_place.data(), options);
        EXPECT_EQ(separate, in_place);
      }
    }
  }
}

TEST(RefineOptions, DefaultsAreValid) {
  std::string why = "unchanged";
  EXPECT_TRUE(RefineOptions().is_valid(&why));
  EXPECT_EQ(why, "unchanged");
  EXPECT_TRUE(RefineOptions().is_valid(nullptr));
}

TEST(RefineOptions, InvalidOptionsThrowNamingTheField) {
  const PlanarChain arm = paper_arm(4);
  const double pose[2] = {1.0, 1.0};
  const std::vector<double> seed(4, 0.1);
  std::vector<double> out(4);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Bad {
    const char* field;
    void (*apply)(RefineOptions&);
  };
  const Bad bad[] = {
      {"backend", [](RefineOptions& o) { o.backend = static_cast<RefineBackend>(7); }},
      {"max_iterations", [](RefineOptions& o) { o.max_iterations = -1; }},
      {"tolerance", [](RefineOptions& o) { o.tolerance = 0; }},
      {"tolerance", [](RefineOptions& o) { o.tolerance = -1e-9; }},
      {"function_tolerance", [](RefineOptions& o) { o.function_tolerance = -1; }},
      {"gradient_tolerance", [](RefineOptions& o) { o.gradient_tolerance = -1; }},
      {"parameter_tolerance",
       [](RefineOptions& o) { o.parameter_tolerance = std::numeric_limits<double>::infinity(); }},
      {"seed_pull", [](RefineOptions& o) { o.seed_pull = -0.1; }},
  };
  for (const Bad& b : bad) {
    RefineOptions options;
    b.apply(options);
    std::string why;
    EXPECT_FALSE(options.is_valid(&why)) << b.field;
    EXPECT_THAT(why, HasSubstr(b.field));
    try {
      refine(arm, nullptr, pose, seed.data(), out.data(), options);
      ADD_FAILURE() << b.field << ": no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr(b.field));
    }
  }
  RefineOptions nan_tolerance;
  nan_tolerance.tolerance = nan;
  EXPECT_FALSE(nan_tolerance.is_valid(nullptr));
}

TEST(Refine, BadArgumentsThrowNamingTheArgument) {
  const PlanarChain arm = paper_arm(4);
  const double pose[2] = {1.0, 1.0};
  const std::vector<double> seed(4, 0.1);
  std::vector<double> out(4);
  const RefineOptions options;
  auto expect_throw = [](auto&& call, const char* name) {
    try {
      call();
      ADD_FAILURE() << name << ": no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr(name));
    }
  };
  const JointPrior wrong_size = JointPrior::paper(5);
  expect_throw([&] { refine(arm, &wrong_size, pose, seed.data(), out.data(), options); }, "limits");
  expect_throw([&] { refine(arm, nullptr, nullptr, seed.data(), out.data(), options); }, "pose");
  expect_throw([&] { refine(arm, nullptr, pose, nullptr, out.data(), options); }, "seed");
  expect_throw([&] { refine(arm, nullptr, pose, seed.data(), nullptr, options); }, "out");
  const double nan_pose[2] = {1.0, std::numeric_limits<double>::quiet_NaN()};
  expect_throw([&] { refine(arm, nullptr, nan_pose, seed.data(), out.data(), options); }, "pose");
  std::vector<double> inf_seed = seed;
  inf_seed[2] = std::numeric_limits<double>::infinity();
  expect_throw([&] { refine(arm, nullptr, pose, inf_seed.data(), out.data(), options); }, "seed");
}

TEST(RefineBackendNames, RoundTripAndRejectUnknown) {
  for (RefineBackend b : {RefineBackend::kTinySolver, RefineBackend::kCeresSolve}) {
    EXPECT_EQ(refine_backend_from_name(refine_backend_name(b)), b);
  }
  EXPECT_STREQ(refine_backend_name(RefineBackend::kTinySolver), "tiny");
  EXPECT_STREQ(refine_backend_name(RefineBackend::kCeresSolve), "ceres");
  try {
    refine_backend_from_name("lbfgs");
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("backend"));
    EXPECT_THAT(e.what(), HasSubstr("lbfgs"));
  }
}

TEST(RefineSummary, UnfilledSummaryIsNoResult) {
  const RefineSummary s;
  EXPECT_FALSE(s.converged);
  EXPECT_LT(s.final_error, 0);
  EXPECT_LT(s.iterations, 0);
}

}  // namespace
}  // namespace innik
