#include "innik/eval/solution_metrics.hpp"

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "expect_invalid.hpp"

#include "innik/core/random.hpp"
#include "innik/robot/kinematics.hpp"
#include "innik/robot/prior.hpp"

namespace innik {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out[i++] = x;
  return out;
}

// A Solutions whose solutions have the given joints (error 0, 1 µs each).
Solutions with_joints(const std::vector<Eigen::VectorXd>& joints) {
  Solutions out;
  out.pose = vec({0, 0});
  for (const auto& j : joints) {
    Solution s;
    s.seed = j;
    s.joints = j;
    s.seed_error = s.error = 0;
    s.converged = true;
    s.iterations = 0;
    s.seconds = 1e-6;
    out.solutions.push_back(s);
  }
  out.seconds = 1e-5;
  return out;
}

// A Solutions with the given errors and per-solution times.
Solutions with_errors(const std::vector<double>& errors, const std::vector<double>& seconds,
                      double pose_seconds) {
  Solutions out;
  out.pose = vec({1, 0});
  for (std::size_t i = 0; i < errors.size(); ++i) {
    Solution s;
    s.joints = s.seed = vec({0.1, 0.2});
    s.error = s.seed_error = errors[i];
    s.seconds = seconds[i];
    out.solutions.push_back(s);
  }
  out.seconds = pose_seconds;
  return out;
}

using innik::testing::expect_invalid;

// ---------------------------------------------------------------- angles

TEST(WrapAngle, MapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrap_angle(0.3), 0.3);
  EXPECT_DOUBLE_EQ(wrap_angle(-0.3), -0.3);
  EXPECT_DOUBLE_EQ(wrap_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi);  // −π is outside (−π, π]
  EXPECT_NEAR(wrap_angle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(2 * kPi + 0.1), 0.1, 1e-12);
  EXPECT_NEAR(wrap_angle(-2 * kPi - 0.1), -0.1, 1e-12);
  EXPECT_NEAR(wrap_angle(3.1 + 20 * kPi), 3.1, 1e-11);
  EXPECT_TRUE(std::isnan(wrap_angle(kNaN)));
  EXPECT_TRUE(std::isnan(wrap_angle(std::numeric_limits<double>::infinity())));
  Rng rng(3);
  for (int i = 0; i < 1000; ++i) {
    const double a = 40 * (rng.uniform() - 0.5);
    const double w = wrap_angle(a);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    const double turns = (a - w) / (2 * kPi);
    EXPECT_NEAR(turns, std::round(turns), 1e-12);
  }
  const Eigen::VectorXd w = wrap_angles(vec({3.1 + 2 * kPi, -kPi, 0.5}));
  EXPECT_NEAR(w[0], 3.1, 1e-12);
  EXPECT_DOUBLE_EQ(w[1], kPi);
  EXPECT_DOUBLE_EQ(w[2], 0.5);
}

TEST(WrappedDistance, AnglesNearPlusMinusPiAreClose) {
  // 3.1 and −3.1 rad are 2π − 6.2 = 0.0832 rad apart, not 6.2.
  EXPECT_NEAR(wrapped_distance(vec({3.1}), vec({-3.1})), 2 * kPi - 6.2, 1e-12);
  EXPECT_NEAR(wrapped_distance(vec({3.1}), vec({-3.1})), 0.0832, 1e-4);
  // Per joint, then Euclidean: (0.0832, 0.3) → sqrt(0.0832² + 0.09).
  const double d0 = 2 * kPi - 6.2;
  EXPECT_NEAR(wrapped_distance(vec({3.1, 0.1}), vec({-3.1, -0.2})), std::sqrt(d0 * d0 + 0.09),
              1e-12);
  // A full turn is no distance.
  EXPECT_NEAR(wrapped_distance(vec({0.4, -1}), vec({0.4 + 2 * kPi, -1 - 4 * kPi})), 0, 1e-12);
  expect_invalid([] { wrapped_distance(vec({1, 2}), vec({1})); }, "b");
}

// ---------------------------------------------------------------- diversity

TEST(Diversity, IdenticalSolutionsHaveNone) {
  const Eigen::VectorXd t = vec({0.3, -1.2, 2.9, 0.0});
  const Diversity d = diversity(with_joints({t, t, t, t, t}));
  EXPECT_EQ(d.mean_pairwise, 0);
  EXPECT_EQ(d.mean_nearest, 0);
  EXPECT_EQ(d.poses, 1);
  // The same configuration a turn away is the same configuration.
  Eigen::VectorXd turned = t;
  turned[2] -= 2 * kPi;
  const Diversity w = diversity(with_joints({t, turned}));
  EXPECT_NEAR(w.mean_pairwise, 0, 1e-12);
  EXPECT_NEAR(w.mean_nearest, 0, 1e-12);
}

TEST(Diversity, MatchesHandComputation) {
  // (0,0), (1,0), (0,2): pair distances 1, 2, √5; nearest 1, 1, 2.
  const Diversity d = diversity(with_joints({vec({0, 0}), vec({1, 0}), vec({0, 2})}));
  EXPECT_NEAR(d.mean_pairwise, (3 + std::sqrt(5.0)) / 3, 1e-12);
  EXPECT_NEAR(d.mean_nearest, 4.0 / 3, 1e-12);
  // Across ±π: (3.1, 0) and (−3.1, 0) are 0.0832 apart.
  const Diversity pm = diversity(with_joints({vec({3.1, 0}), vec({-3.1, 0})}));
  EXPECT_NEAR(pm.mean_pairwise, 2 * kPi - 6.2, 1e-12);
  EXPECT_NEAR(pm.mean_nearest, 2 * kPi - 6.2, 1e-12);
  // One joint at 0, 1, 3, −2: the pair (3, −2) is 2π − 5 = 1.283 apart
  // across ±π, not 5. Pairs 1, 3, 2, 2, 3, 2π − 5; nearest 1, 1, 2π − 5, 2π − 5.
  const double w = 2 * kPi - 5;
  const Diversity l = diversity(with_joints({vec({0}), vec({1}), vec({3}), vec({-2})}));
  EXPECT_NEAR(l.mean_pairwise, (11 + w) / 6, 1e-12);
  EXPECT_NEAR(l.mean_nearest, (2 + 2 * w) / 4, 1e-12);
}

TEST(Diversity, UndefinedBelowTwoSolutionsAndSkippedInMean) {
  const Diversity one = diversity(with_joints({vec({1, 2})}));
  EXPECT_TRUE(std::isnan(one.mean_pairwise));
  EXPECT_TRUE(std::isnan(one.mean_nearest));
  EXPECT_EQ(one.poses, 0);
  // Non-finite joints are left out.
  const Diversity nan_row = diversity(with_joints({vec({1, 2}), vec({kNaN, 0}), vec({1, 3})}));
  EXPECT_NEAR(nan_row.mean_pairwise, 1, 1e-12);
  const std::vector<Solutions> poses = {
      with_joints({vec({0, 0}), vec({1, 0})}),  // 1, 1
      with_joints({vec({0.5, 0})}),             // undefined
      with_joints({vec({0, 0}), vec({0, 3})}),  // 3, 3
  };
  const Diversity mean = mean_diversity(poses);
  EXPECT_EQ(mean.poses, 2);
  EXPECT_NEAR(mean.mean_pairwise, 2, 1e-12);
  EXPECT_NEAR(mean.mean_nearest, 2, 1e-12);
}

// ---------------------------------------------------------------- success, rmse, times

TEST(SuccessRate, CountsSolutionsAndPoses) {
  const std::vector<Solutions> results = {
      with_errors({1e-10, 1e-7, 1e-3}, {1e-6, 2e-6, 3e-6}, 1e-3),
      with_errors({1e-2, kNaN}, {4e-6, 5e-6}, 2e-3),
  };
  const SuccessRate loose = success_rate(results, 1e-6);
  EXPECT_EQ(loose.solutions, 5);
  EXPECT_EQ(loose.poses, 2);
  EXPECT_DOUBLE_EQ(loose.threshold, 1e-6);
  EXPECT_DOUBLE_EQ(loose.solution_rate, 2.0 / 5);
  EXPECT_DOUBLE_EQ(loose.pose_rate, 1.0 / 2);
  const SuccessRate strict = success_rate(results, 1e-9);
  EXPECT_DOUBLE_EQ(strict.solution_rate, 1.0 / 5);
  EXPECT_DOUBLE_EQ(strict.pose_rate, 1.0 / 2);
  const SuccessRate none = success_rate({}, 1e-6);
  EXPECT_TRUE(std::isnan(none.solution_rate));
  EXPECT_TRUE(std::isnan(none.pose_rate));
  expect_invalid([&] { success_rate(results, 0); }, "threshold");
  expect_invalid([&] { success_rate(results, kNaN); }, "threshold");
}

TEST(SolutionRmse, IsRootMeanSquareOverAllSolutions) {
  const std::vector<Solutions> results = {
      with_errors({3, 4}, {1e-6, 1e-6}, 1e-5),
      with_errors({0}, {1e-6}, 1e-5),
  };
  EXPECT_NEAR(solution_rmse(results), std::sqrt(25.0 / 3), 1e-12);
  EXPECT_TRUE(std::isnan(solution_rmse({})));
}

TEST(Quantile, InterpolatesBetweenOrderStatistics) {
  EXPECT_DOUBLE_EQ(quantile({3, 1, 2}, 0.5), 2);
  EXPECT_DOUBLE_EQ(quantile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile({1, 2, 3}, 0.99), 2.98);  // position 1.98
  EXPECT_DOUBLE_EQ(quantile({1, 2, 3}, 0), 1);
  EXPECT_DOUBLE_EQ(quantile({1, 2, 3}, 1), 3);
  EXPECT_DOUBLE_EQ(quantile({7}, 0.99), 7);
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
  expect_invalid([] { quantile({1}, 1.5); }, "q");
}

TEST(SolveTimes, MedianAndP99InMicroseconds) {
  const std::vector<Solutions> results = {
      with_errors({0, 0}, {1e-6, 3e-6}, 1e-3),
      with_errors({0, 0}, {2e-6, -1}, 3e-3),  // −1: an unset timing, skipped
      with_errors({0}, {4e-6}, 2e-3),
  };
  const SolveTimes t = solve_times(results);
  EXPECT_EQ(t.per_pose.count, 3);
  EXPECT_NEAR(t.per_pose.median_us, 2000, 1e-9);
  EXPECT_NEAR(t.per_pose.p99_us, 2980, 1e-9);  // 2000 + 0.98 · 1000
  EXPECT_EQ(t.per_solution.count, 4);          // 1, 2, 3, 4 µs
  EXPECT_NEAR(t.per_solution.median_us, 2.5, 1e-9);
  EXPECT_NEAR(t.per_solution.p99_us, 3.97, 1e-9);  // position 2.97
  const SolveTimes empty = solve_times({});
  EXPECT_EQ(empty.per_pose.count, 0);
  EXPECT_TRUE(std::isnan(empty.per_pose.median_us));
}

TEST(SummarizeSolutions, CollectsEveryMetric) {
  const std::vector<Solutions> results = {
      with_errors({1e-10, 1e-7}, {1e-6, 2e-6}, 1e-3),
      with_errors({1e-2}, {3e-6}, 2e-3),
  };
  const SolutionReport r = summarize_solutions(results);
  EXPECT_EQ(r.poses, 2);
  EXPECT_EQ(r.solutions, 3);
  EXPECT_DOUBLE_EQ(r.success.solution_rate, 2.0 / 3);  // 1e-10 and 1e-7 pass 1e-6
  EXPECT_DOUBLE_EQ(r.success_strict.solution_rate, 1.0 / 3);
  EXPECT_DOUBLE_EQ(r.success.pose_rate, 0.5);
  EXPECT_NEAR(r.rmse, std::sqrt((1e-20 + 1e-14 + 1e-4) / 3), 1e-15);
  EXPECT_NEAR(r.times.per_pose.median_us, 1500, 1e-9);
  EXPECT_EQ(r.diversity.poses, 1);  // the second pose has one solution
  EXPECT_EQ(r.diversity.mean_pairwise, 0);
  EXPECT_TRUE(std::isnan(r.posterior_mmd));
  EXPECT_EQ(r.posterior_poses, 0);
  const std::vector<PosteriorTarget> one = {PosteriorTarget(RowMatrixXd::Zero(10, 2))};
  expect_invalid([&] { summarize_solutions(results, &one); }, "targets");
}

// ---------------------------------------------------------------- posterior

RowMatrixXd random_rows(Rng& rng, int rows, int cols, double scale) {
  RowMatrixXd m(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) m(i, j) = scale * rng.normal();
  }
  return m;
}

Solutions from_rows(const RowMatrixXd& rows) {
  std::vector<Eigen::VectorXd> joints;
  for (Eigen::Index i = 0; i < rows.rows(); ++i) joints.push_back(rows.row(i).transpose());
  return with_joints(joints);
}

TEST(PosteriorTarget, MatchesMmd2OnWrappedSamples) {
  Rng rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    // Scale 2 puts many angles beyond ±π, so the wrapping matters.
    const RowMatrixXd ref = random_rows(rng, 40 + trial, 4, 2.0);
    const Solutions sol = from_rows(random_rows(rng, 10, 4, 2.0));
    const PosteriorTarget target(ref, kPosteriorMmdWidths, 77);
    ASSERT_TRUE(target.defined());
    EXPECT_EQ(target.in_radius(), 77);
    EXPECT_EQ(target.size(), ref.rows());
    const double direct = posterior_mmd(sol, ref);
    EXPECT_NEAR(target.mmd(sol), direct, 1e-12);
    // And mmd2 itself on the wrapped samples.
    RowMatrixXd x(10, 4);
    for (int i = 0; i < 10; ++i) x.row(i) = wrap_angles(sol.solutions[i].joints).transpose();
    const RowMatrixXd y = ref.unaryExpr([](double a) { return wrap_angle(a); });
    EXPECT_NEAR(direct, mmd2(x, y, {0.05, 0.2, 0.9}, MmdEstimator::kUnbiased), 1e-14);
  }
}

TEST(PosteriorTarget, SkippedWithTooFewSamples) {
  Rng rng(5);
  const RowMatrixXd few = random_rows(rng, kMinReferenceSamples - 1, 3, 0.5);
  const Solutions sol = from_rows(random_rows(rng, 10, 3, 0.5));
  const PosteriorTarget target(few);
  EXPECT_FALSE(target.defined());
  EXPECT_TRUE(std::isnan(target.mmd(sol)));
  EXPECT_TRUE(std::isnan(posterior_mmd(sol, few)));
  // One solution: the unbiased estimator needs two.
  const RowMatrixXd enough = random_rows(rng, 20, 3, 0.5);
  EXPECT_TRUE(std::isnan(PosteriorTarget(enough).mmd(from_rows(enough.topRows(1)))));
  expect_invalid([&] { PosteriorTarget(enough).mmd(from_rows(random_rows(rng, 3, 2, 1))); },
                 "solutions");
  RowMatrixXd bad = enough;
  bad(3, 1) = kNaN;
  expect_invalid([&] { PosteriorTarget t(bad); }, "reference");
  expect_invalid([&] { PosteriorTarget t(enough, {}); }, "widths_sq");
  expect_invalid([&] { PosteriorTarget t(enough, {0.1, -1}); }, "widths_sq");
}

TEST(ReferencePosteriorOptions, Validation) {
  std::string why;
  EXPECT_TRUE(ReferencePosteriorOptions{}.is_valid(&why));
  ReferencePosteriorOptions o;
  o.samples = 0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_THAT(why, HasSubstr("samples"));
  o = {};
  o.radius = 0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_THAT(why, HasSubstr("radius"));
  o = {};
  o.max_per_target = 5;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_THAT(why, HasSubstr("max_per_target"));
  o.max_per_target = 0;
  EXPECT_TRUE(o.is_valid(nullptr));
}

std::shared_ptr<const Robot> arm4() { return std::make_shared<PlanarChain>(paper_arm(4)); }

ReferencePosteriorOptions small_reference(std::uint64_t seed) {
  ReferencePosteriorOptions o;
  o.samples = 1000000;  // 10^6: a quarter of the default, to stay fast
  o.seed = seed;
  return o;
}

// Reachable targets fk(θ), θ ~ prior, from a fixed seed.
std::vector<Eigen::VectorXd> targets(const Robot& robot, const JointPrior& prior, int count,
                                     std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Eigen::VectorXd> out;
  Eigen::VectorXd theta(robot.dof());
  for (int i = 0; i < count; ++i) {
    prior.sample(rng, theta.data());
    out.push_back(robot.forward(theta));
  }
  return out;
}

TEST(ReferencePosterior, SamplesLieWithinTheRadiusAndAreDeterministic) {
  const auto robot = arm4();
  const JointPrior prior = JointPrior::paper(4);
  ReferencePosteriorOptions o = small_reference(1);
  o.samples = 200000;
  o.max_per_target = 0;
  const ReferencePosterior ref(robot, prior, o);
  const ReferencePosterior again(robot, prior, o);
  for (const Eigen::VectorXd& pose : targets(*robot, prior, 5, 21)) {
    std::int64_t count = -1;
    const RowMatrixXd s = ref.samples_near(pose, &count);
    EXPECT_EQ(count, s.rows());
    EXPECT_GT(count, 0);
    for (Eigen::Index i = 0; i < s.rows(); ++i) {
      EXPECT_LT((robot->forward(s.row(i).transpose()) - pose).norm(), o.radius);
    }
    EXPECT_EQ(again.samples_near(pose), s);
  }
  // A cap keeps the first samples in draw order.
  o.max_per_target = 10;
  const ReferencePosterior capped(robot, prior, o);
  const Eigen::VectorXd pose = targets(*robot, prior, 1, 21)[0];
  const RowMatrixXd all = ref.samples_near(pose);
  ASSERT_GE(all.rows(), 10);
  std::int64_t count = -1;
  EXPECT_EQ(capped.samples_near(pose, &count), all.topRows(10));
  EXPECT_EQ(count, all.rows());
  // An unreachable target has no samples, so its score is skipped.
  const PosteriorTarget far = ref.target(vec({10, 0}));
  EXPECT_EQ(far.size(), 0);
  EXPECT_FALSE(far.defined());
  EXPECT_TRUE(std::isnan(far.mmd(from_rows(RowMatrixXd::Zero(3, 4)))));
}

TEST(ReferencePosterior, BadArgumentsThrow) {
  const auto robot = arm4();
  ReferencePosteriorOptions o;
  o.samples = 1000;
  expect_invalid([&] { ReferencePosterior r(nullptr, JointPrior::paper(4), o); }, "robot");
  expect_invalid([&] { ReferencePosterior r(robot, JointPrior::paper(3), o); }, "prior");
  o.radius = -1;
  expect_invalid([&] { ReferencePosterior r(robot, JointPrior::paper(4), o); }, "radius");
  o.radius = 0.02;
  const ReferencePosterior ref(robot, JointPrior::paper(4), o);
  expect_invalid([&] { ref.samples_near(vec({1, 2, 3})); }, "pose");
  expect_invalid([&] { ref.samples_near(vec({1, kNaN})); }, "pose");
}

// The metric's purpose: a sampler that draws from the posterior scores far
// better than one that returns one (correct) solution k times.
TEST(ReferencePosterior, RanksAPosteriorSamplerFarAboveARepeatedSolution) {
  const auto robot = arm4();
  const JointPrior prior = JointPrior::paper(4);
  const ReferencePosterior ref(robot, prior, small_reference(1));
  // An independent rejection sample for the same targets: another seed.
  const ReferencePosterior other(robot, prior, small_reference(2));
  constexpr int kK = 10;
  double good_sum = 0, bad_sum = 0;
  int scored = 0;
  for (const Eigen::VectorXd& pose : targets(*robot, prior, 6, 99)) {
    const PosteriorTarget target = ref.target(pose);
    const RowMatrixXd draws = other.samples_near(pose);
    ASSERT_TRUE(target.defined()) << "only " << target.size() << " reference samples";
    ASSERT_GE(draws.rows(), kK);
    const Solutions posterior_sampler = from_rows(draws.topRows(kK));
    const Solutions repeated = from_rows(draws.topRows(1).replicate(kK, 1));
    const double good = target.mmd(posterior_sampler);
    const double bad = target.mmd(repeated);
    EXPECT_LT(good, bad) << "target " << pose.transpose();
    good_sum += good;
    bad_sum += bad;
    ++scored;
  }
  const double good_mean = good_sum / scored, bad_mean = bad_sum / scored;
  EXPECT_LT(good_mean, 0.25 * bad_mean) << good_mean << " vs " << bad_mean;
  EXPECT_LT(std::abs(good_mean), 0.2);  // unbiased: near 0 for the right distribution
}

}  // namespace
}  // namespace innik
