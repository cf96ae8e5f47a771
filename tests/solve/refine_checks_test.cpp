// refine() with joint limits, with out aliasing seed, and its checks of
// options and arguments; the backends' names; an unfilled summary.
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
