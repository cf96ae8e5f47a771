#include "innik/robot/prior.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "expect_invalid.hpp"

#include <cmath>

namespace innik {
namespace {

using innik::testing::expect_invalid;

using ::testing::HasSubstr;

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(v.size());
  int i = 0;
  for (double x : v) out[i++] = x;
  return out;
}

TEST(JointPrior, PaperDefault) {
  const JointPrior p = JointPrior::paper(5);
  EXPECT_EQ(p.dof(), 5);
  EXPECT_EQ(p.mean(), Eigen::VectorXd::Zero(5));
  EXPECT_EQ(p.std(), Eigen::VectorXd::Constant(5, 0.5));
  EXPECT_FALSE(p.has_limits());
}

TEST(JointPrior, SampleMomentsMatch) {
  const JointPrior p(vec({0.0, 1.0, -2.0}), vec({0.5, 0.1, 2.0}));
  Rng rng(11);
  const int n = 200000;
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(3), sq = Eigen::VectorXd::Zero(3);
  double theta[3];
  for (int i = 0; i < n; ++i) {
    p.sample(rng, theta);
    for (int j = 0; j < 3; ++j) {
      sum[j] += theta[j];
      sq[j] += theta[j] * theta[j];
    }
  }
  for (int j = 0; j < 3; ++j) {
    const double mean = sum[j] / n;
    const double var = sq[j] / n - mean * mean;
    const double s = p.std()[j];
    // 5 standard errors of the mean and of the variance.
    EXPECT_NEAR(mean, p.mean()[j], 5 * s / std::sqrt(n));
    EXPECT_NEAR(var, s * s, 5 * s * s * std::sqrt(2.0 / n));
  }
}

TEST(JointPrior, TruncatedNeverLeavesLimits) {
  const JointPrior p(vec({0.0, 0.0}), vec({0.5, 1.0}), vec({-0.1, 0.5}), vec({0.3, 4.0}));
  EXPECT_TRUE(p.has_limits());
  Rng rng(5);
  double theta[2];
  double lo0 = 1e9, hi0 = -1e9;
  for (int i = 0; i < 100000; ++i) {
    p.sample(rng, theta);
    ASSERT_TRUE(p.within_limits(theta)) << theta[0] << " " << theta[1];
    lo0 = std::min(lo0, theta[0]);
    hi0 = std::max(hi0, theta[0]);
  }
  // The samples fill the interval, not a corner of it.
  EXPECT_LT(lo0, -0.09);
  EXPECT_GT(hi0, 0.29);
}

TEST(JointPrior, OneSidedTruncationMean) {
  // Half-normal: mean of N(0,1) truncated to [0, ∞) is sqrt(2/π).
  const JointPrior p(vec({0.0}), vec({1.0}), vec({0.0}), vec({INFINITY}));
  Rng rng(9);
  double sum = 0, theta;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    p.sample(rng, &theta);
    ASSERT_GE(theta, 0.0);
    sum += theta;
  }
  EXPECT_NEAR(sum / n, std::sqrt(2 / M_PI), 5 * 0.6 / std::sqrt(n));
}

TEST(JointPrior, RejectsBadArguments) {
  expect_invalid([] { JointPrior(vec({0, 0}), vec({0.5})); }, "std");
  expect_invalid([] { JointPrior(vec({0, 0}), vec({0.5, 0.0})); }, "std[1]");
  expect_invalid([] { JointPrior(vec({0, 0}), vec({-1, 1})); }, "std[0]");
  expect_invalid([] { JointPrior(vec({NAN, 0}), vec({1, 1})); }, "mean[0]");
  expect_invalid([] { JointPrior(vec({0}), vec({INFINITY})); }, "std[0]");
  expect_invalid([] { JointPrior(vec({0}), vec({1}), vec({1}), vec({-1})); }, "lower[0]");
  expect_invalid([] { JointPrior(vec({0, 0}), vec({1, 1}), vec({0}), vec({1, 1})); }, "lower");
  expect_invalid([] { JointPrior(vec({0}), vec({1}), vec({0}), vec({1, 2})); }, "upper");
  expect_invalid([] { JointPrior(vec({0}), vec({0.01}), vec({5}), vec({6})); }, "lower/upper[0]");
  expect_invalid([] { JointPrior(Eigen::VectorXd(), Eigen::VectorXd()); }, "mean");
  expect_invalid([] { JointPrior::paper(0); }, "dof");
}

TEST(JointPrior, UniformFillsTheLimitsWithUniformMoments) {
  // Panda-like limits, one continuous joint (a full turn is sampled), one
  // one-sided limit (a full turn below it).
  const JointPrior p = JointPrior::uniform(vec({-2.8973, -3.0718, -INFINITY, -INFINITY}),
                                           vec({2.8973, -0.0698, INFINITY, 1.0}));
  EXPECT_EQ(p.kind(), PriorKind::kUniform);
  EXPECT_TRUE(p.has_limits());
  EXPECT_TRUE(std::isinf(p.lower()[2]));
  const double lo[] = {-2.8973, -3.0718, -M_PI, 1.0 - 2 * M_PI};
  const double hi[] = {2.8973, -0.0698, M_PI, 1.0};
  Rng rng(11);
  const int n = 200000;
  Eigen::Vector4d sum = Eigen::Vector4d::Zero(), sum2 = Eigen::Vector4d::Zero();
  double theta[4];
  for (int i = 0; i < n; ++i) {
    p.sample(rng, theta);
    ASSERT_TRUE(p.within_limits(theta));
    for (int j = 0; j < 4; ++j) {
      ASSERT_GE(theta[j], lo[j]);
      ASSERT_LE(theta[j], hi[j]);
      sum[j] += theta[j];
      sum2[j] += theta[j] * theta[j];
    }
  }
  for (int j = 0; j < 4; ++j) {
    const double width = hi[j] - lo[j], mean = 0.5 * (lo[j] + hi[j]);
    const double var = width * width / 12;
    EXPECT_NEAR(p.mean()[j], mean, 1e-15);
    EXPECT_NEAR(p.std()[j], std::sqrt(var), 1e-15);
    // Mean within 5 standard errors; variance within 2 %.
    EXPECT_NEAR(sum[j] / n, mean, 5 * std::sqrt(var / n)) << "joint " << j;
    EXPECT_NEAR(sum2[j] / n - (sum[j] / n) * (sum[j] / n), var, 0.02 * var) << "joint " << j;
  }
}

TEST(JointPrior, UniformRejectsEmptyIntervals) {
  expect_invalid([] { JointPrior::uniform(vec({0.0}), vec({0.0})); }, "lower[0]");
  expect_invalid([] { JointPrior::uniform(vec({0.0, 1.0}), vec({1.0, 0.5})); }, "lower[1]");
  expect_invalid([] { JointPrior::uniform(vec({NAN}), vec({1.0})); }, "lower/upper[0]");
  expect_invalid([] { JointPrior::uniform(vec({0.0}), vec({1.0, 2.0})); }, "upper");
}

}  // namespace
}  // namespace innik
