// refine() on reachable, out-of-reach, boundary and singular problems, for
// every backend and 4-6 joints; the backends agree. Limits and checks:
// refine_checks_test.cpp.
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
#include "refine_cases.hpp"

namespace innik {
namespace {

using innik::testing::all_finite;
using innik::testing::Case;
using innik::testing::distance;
using innik::testing::fk_error;
using innik::testing::make_cases;
using innik::testing::with_backend;
using ::testing::HasSubstr;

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

}  // namespace
}  // namespace innik
