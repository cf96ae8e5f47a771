#include "innik/density/density.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "expect_invalid.hpp"

namespace innik {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

// Draws n rows of N(mean, cov) with the test's own Cholesky factor, so fits
// are checked against data that does not come from the code under test.
RowMatrixXd draw_reference(const Eigen::VectorXd& mean, const Eigen::MatrixXd& cov, int n,
                           std::uint64_t seed) {
  const Eigen::MatrixXd l = cov.llt().matrixL();
  Rng rng(seed);
  RowMatrixXd out(n, mean.size());
  Eigen::VectorXd eps(mean.size());
  for (int r = 0; r < n; ++r) {
    for (Eigen::Index i = 0; i < eps.size(); ++i) eps[i] = rng.normal();
    out.row(r) = (mean + l * eps).transpose();
  }
  return out;
}

Eigen::VectorXd sample_mean(const RowMatrixXd& x) { return x.colwise().mean().transpose(); }

Eigen::MatrixXd sample_cov(const RowMatrixXd& x) {
  const RowMatrixXd c = x.rowwise() - x.colwise().mean();
  return (c.transpose() * c) / static_cast<double>(x.rows() - 1);
}

// Mean within 5 standard errors sqrt(S_ii / n); covariance within 5 standard
// errors sqrt((S_ii S_jj + S_ij²) / n), the Gaussian variance of x_i x_j.
// inflation scales the variances when two independent errors add up.
void expect_moments(const Eigen::VectorXd& mean, const Eigen::MatrixXd& cov,
                    const Eigen::VectorXd& true_mean, const Eigen::MatrixXd& true_cov, double n,
                    double inflation = 1.0) {
  ASSERT_EQ(mean.size(), true_mean.size());
  ASSERT_EQ(cov.rows(), true_cov.rows());
  ASSERT_EQ(cov.cols(), true_cov.cols());
  for (Eigen::Index i = 0; i < true_mean.size(); ++i) {
    const double se = std::sqrt(inflation * true_cov(i, i) / n);
    EXPECT_NEAR(mean[i], true_mean[i], 5 * se) << "mean[" << i << "]";
    for (Eigen::Index j = 0; j < true_mean.size(); ++j) {
      const double se_c = std::sqrt(
          inflation * (true_cov(i, i) * true_cov(j, j) + true_cov(i, j) * true_cov(i, j)) / n);
      EXPECT_NEAR(cov(i, j), true_cov(i, j), 5 * se_c) << "cov(" << i << ", " << j << ")";
    }
  }
}

Eigen::MatrixXd correlated_cov3() {
  Eigen::MatrixXd c(3, 3);
  c << 2.0, 0.8, -0.4,  //
      0.8, 1.0, 0.1,    //
      -0.4, 0.1, 0.5;
  return c;
}

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out[i++] = x;
  return out;
}

// Runs f, expects std::invalid_argument whose message contains needle.
using innik::testing::expect_invalid;

bool is_pd(const Eigen::MatrixXd& c) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(c);
  return eig.info() == Eigen::Success && eig.eigenvalues().minCoeff() > 0;
}

// The joint [x (2-D), z (2-D)] used by the conditional tests.
Eigen::VectorXd joint_mean4() { return vec({0.5, -1.0, 2.0, 0.0}); }
Eigen::MatrixXd joint_cov4() {
  Eigen::MatrixXd c(4, 4);
  c << 1.0, 0.3, 0.6, -0.2,  //
      0.3, 0.8, 0.1, 0.4,    //
      0.6, 0.1, 1.5, 0.3,    //
      -0.2, 0.4, 0.3, 1.2;
  return c;
}

TEST(DensityKindTest, NamesRoundTrip) {
  for (DensityKind kind :
       {DensityKind::kStandardNormal, DensityKind::kGaussian, DensityKind::kConditionalGaussian,
        DensityKind::kGaussianMixture, DensityKind::kConditionalGaussianMixture}) {
    EXPECT_EQ(density_kind_from_name(density_kind_name(kind)), kind);
  }
  EXPECT_STREQ(density_kind_name(DensityKind::kGaussianMixture), "gmm");
  EXPECT_STREQ(density_kind_name(DensityKind::kConditionalGaussianMixture), "conditional-gmm");
  EXPECT_STREQ(density_kind_name(DensityKind::kStandardNormal), "standard-normal");
  EXPECT_STREQ(density_kind_name(DensityKind::kGaussian), "gaussian");
  EXPECT_STREQ(density_kind_name(DensityKind::kConditionalGaussian), "conditional-gaussian");
}

TEST(DensityKindTest, UnknownNameListsValidNames) {
  try {
    // ("gmm" was the unknown name here until the mixtures made it valid.)
    density_kind_from_name("flow");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("name"));
    EXPECT_THAT(e.what(), HasSubstr("standard-normal"));
    EXPECT_THAT(e.what(), HasSubstr("conditional-gaussian"));
    EXPECT_THAT(e.what(), HasSubstr("conditional-gmm"));
    EXPECT_THAT(e.what(), HasSubstr("'flow'"));
  }
}

TEST(StandardNormalTest, SamplesHaveZeroMeanIdentityCovariance) {
  StandardNormal density(3);
  EXPECT_EQ(density.kind(), DensityKind::kStandardNormal);
  EXPECT_EQ(density.dim(), 3);
  EXPECT_EQ(density.pose_dim(), 0);
  EXPECT_FALSE(density.conditional());
  Rng rng(11);
  const int n = 100000;
  const RowMatrixXd z = density.sample(rng, n);
  ASSERT_EQ(z.rows(), n);
  ASSERT_EQ(z.cols(), 3);
  expect_moments(sample_mean(z), sample_cov(z), Eigen::VectorXd::Zero(3),
                 Eigen::MatrixXd::Identity(3, 3), n);
}

TEST(StandardNormalTest, LogProbMatchesFormula) {
  StandardNormal density(2);
  const double z[] = {0.3, -1.2};
  const double expected = -std::log(2 * kPi) - 0.5 * (0.3 * 0.3 + 1.2 * 1.2);
  EXPECT_NEAR(density.log_prob(z, nullptr), expected, 1e-14);
}

TEST(GaussianTest, FitRecoversMeanAndCovarianceOf200kSamples) {
  const Eigen::VectorXd mean = vec({1.0, -2.0, 0.5});
  const Eigen::MatrixXd cov = correlated_cov3();
  const int n = 200000;
  const RowMatrixXd z = draw_reference(mean, cov, n, 20240501);
  GaussianFitReport report;
  const Gaussian g = Gaussian::fit(z, {}, &report);
  EXPECT_EQ(g.kind(), DensityKind::kGaussian);
  EXPECT_EQ(g.dim(), 3);
  EXPECT_EQ(report.samples, n);
  EXPECT_FALSE(report.regularized);
  // Eigenvalue standard error of a Gaussian sample covariance: λ sqrt(2 / n).
  const Eigen::VectorXd lambda = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(cov).eigenvalues();
  EXPECT_NEAR(report.min_eigenvalue, lambda[0], 5 * lambda[0] * std::sqrt(2.0 / n));
  EXPECT_NEAR(report.max_eigenvalue, lambda[2], 5 * lambda[2] * std::sqrt(2.0 / n));
  EXPECT_THAT(report.message, HasSubstr("200000 samples"));
  expect_moments(g.mean(), g.covariance(), mean, cov, n);
  // The fit is exactly the sample moments with the N-1 denominator.
  EXPECT_LT((g.mean() - sample_mean(z)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((g.covariance() - sample_cov(z)).cwiseAbs().maxCoeff(), 1e-12);
  // Cholesky factor is lower triangular and reproduces the covariance.
  const Eigen::MatrixXd& l = g.cholesky_l();
  EXPECT_EQ(l(0, 1), 0.0);
  EXPECT_EQ(l(0, 2), 0.0);
  EXPECT_EQ(l(1, 2), 0.0);
  EXPECT_LT((l * l.transpose() - g.covariance()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(GaussianTest, UnbiasedCovarianceOfTwoRows) {
  RowMatrixXd z(2, 1);
  z << 1.0, 3.0;
  const Gaussian g = Gaussian::fit(z);
  EXPECT_DOUBLE_EQ(g.mean()[0], 2.0);
  EXPECT_DOUBLE_EQ(g.covariance()(0, 0), 2.0);  // ((1-2)² + (3-2)²) / (2-1)
}

TEST(GaussianTest, SamplingReproducesMeanAndCovariance) {
  const Eigen::VectorXd mean = vec({-0.5, 3.0, 1.0});
  const Eigen::MatrixXd cov = correlated_cov3();
  const Gaussian g(mean, cov);
  Rng rng(7);
  const int n = 200000;
  const RowMatrixXd z = g.sample(rng, n);
  ASSERT_EQ(z.rows(), n);
  ASSERT_EQ(z.cols(), 3);
  expect_moments(sample_mean(z), sample_cov(z), mean, cov, n);
}

TEST(GaussianTest, LogProbMatchesHandComputed2D) {
  Eigen::MatrixXd cov(2, 2);
  cov << 2.0, 0.6, 0.6, 1.0;
  const Gaussian g(vec({1.0, -2.0}), cov);
  // det = 2 - 0.36 = 1.64; cov⁻¹ = [[1, -0.6], [-0.6, 2]] / 1.64;
  // r = z - mean = (-0.5, 1): rᵀ cov⁻¹ r = (0.25 + 0.6 + 2) / 1.64.
  const double z[] = {0.5, -1.0};
  const double expected = -std::log(2 * kPi) - 0.5 * std::log(1.64) - 0.5 * (2.85 / 1.64);
  EXPECT_NEAR(g.log_prob(z, nullptr), expected, 1e-13);
  const double at_mean[] = {1.0, -2.0};
  EXPECT_NEAR(g.log_prob(at_mean, nullptr), -std::log(2 * kPi) - 0.5 * std::log(1.64), 1e-13);
}

TEST(GaussianTest, RegularizesDuplicatedColumn) {
  const int n = 5000;
  RowMatrixXd base = draw_reference(vec({0.0, 1.0}), Eigen::MatrixXd::Identity(2, 2), n, 3);
  RowMatrixXd z(n, 3);
  z << base, base.col(0);  // column 2 duplicates column 0: rank 2
  GaussianFitReport report;
  const Gaussian g = Gaussian::fit(z, {}, &report);
  EXPECT_TRUE(report.regularized);
  EXPECT_EQ(report.samples, n);
  EXPECT_LT(report.min_eigenvalue, 1e-9 * report.max_eigenvalue);
  EXPECT_THAT(report.message, HasSubstr("smallest eigenvalue"));
  EXPECT_THAT(report.message, HasSubstr("floor"));
  EXPECT_TRUE(g.covariance().allFinite());
  EXPECT_TRUE(is_pd(g.covariance()));
  // The floor is 1e-9 × largest eigenvalue; the other eigenvalues stay.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(g.covariance());
  EXPECT_NEAR(eig.eigenvalues()[0], 1e-9 * report.max_eigenvalue,
              1e-3 * 1e-9 * report.max_eigenvalue);
  EXPECT_NEAR(eig.eigenvalues()[2], report.max_eigenvalue, 1e-12 * report.max_eigenvalue);
  const double lp = g.log_prob(z.row(0).data(), nullptr);
  EXPECT_TRUE(std::isfinite(lp));
  Rng rng(5);
  const RowMatrixXd s = g.sample(rng, 100);
  EXPECT_TRUE(s.allFinite());
  // Samples keep the duplicate: the collapsed direction has std ~3e-5.
  EXPECT_LT((s.col(2) - s.col(0)).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(GaussianTest, RegularizesConstantData) {
  RowMatrixXd z = RowMatrixXd::Constant(10, 2, 4.0);
  GaussianFitReport report;
  const Gaussian g = Gaussian::fit(z, {}, &report);
  EXPECT_TRUE(report.regularized);
  EXPECT_EQ(report.max_eigenvalue, 0.0);
  // Largest eigenvalue 0, so the absolute floor applies: covariance = 1e-12 I.
  EXPECT_LT((g.covariance() - 1e-12 * Eigen::MatrixXd::Identity(2, 2)).cwiseAbs().maxCoeff(),
            1e-24);
  EXPECT_TRUE(is_pd(g.covariance()));
  EXPECT_DOUBLE_EQ(g.mean()[0], 4.0);
  const double lp = g.log_prob(g.mean().data(), nullptr);
  EXPECT_TRUE(std::isfinite(lp));
  EXPECT_NEAR(lp, -std::log(2 * kPi) - std::log(1e-12), 1e-9);
}

TEST(GaussianTest, CustomFloorIsUsed) {
  RowMatrixXd z = RowMatrixXd::Constant(4, 1, -1.0);
  GaussianFitOptions options;
  options.min_eigenvalue_abs = 0.25;
  GaussianFitReport report;
  const Gaussian g = Gaussian::fit(z, options, &report);
  EXPECT_TRUE(report.regularized);
  EXPECT_NEAR(g.covariance()(0, 0), 0.25, 1e-15);
  EXPECT_THAT(report.message, HasSubstr("0.25"));
}

TEST(ConditionalGaussianTest, ConstructedConditionalMatchesFormula) {
  const Eigen::VectorXd mu = joint_mean4();
  const Eigen::MatrixXd s = joint_cov4();
  const ConditionalGaussian cg(2, mu, s);
  EXPECT_EQ(cg.kind(), DensityKind::kConditionalGaussian);
  EXPECT_EQ(cg.dim(), 2);
  EXPECT_EQ(cg.pose_dim(), 2);
  EXPECT_TRUE(cg.conditional());
  const Eigen::VectorXd x = vec({1.2, -0.4});
  const Eigen::MatrixXd sxx = s.topLeftCorner(2, 2);
  const Eigen::MatrixXd szx = s.bottomLeftCorner(2, 2);
  const Eigen::MatrixXd gain = szx * sxx.inverse();
  const Eigen::VectorXd mean = mu.tail(2) + gain * (x - mu.head(2));
  const Eigen::MatrixXd cov = s.bottomRightCorner(2, 2) - gain * szx.transpose();
  EXPECT_LT((cg.conditional_mean(x) - mean).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((cg.conditional_covariance() - cov).cwiseAbs().maxCoeff(), 1e-12);
  // log p(z | x) equals the density of N(mean, cov).
  const Gaussian g(mean, cov);
  const double z[] = {2.5, 0.7};
  EXPECT_NEAR(cg.log_prob(z, x.data()), g.log_prob(z, nullptr), 1e-12);
}

TEST(ConditionalGaussianTest, FitRecoversKnownConditional) {
  const Eigen::VectorXd mu = joint_mean4();
  const Eigen::MatrixXd s = joint_cov4();
  const int n = 200000;
  const RowMatrixXd joint = draw_reference(mu, s, n, 99);
  const RowMatrixXd poses = joint.leftCols(2);
  const RowMatrixXd z = joint.rightCols(2);
  GaussianFitReport report;
  const ConditionalGaussian cg = ConditionalGaussian::fit(poses, z, {}, &report);
  EXPECT_EQ(report.samples, n);
  EXPECT_FALSE(report.regularized);
  EXPECT_EQ(cg.pose_dim(), 2);
  EXPECT_EQ(cg.dim(), 2);
  expect_moments(cg.joint_mean(), cg.joint_covariance(), mu, s, n);

  // Analytic z | x at a fixed pose.
  const Eigen::VectorXd x = vec({1.2, -0.4});
  const Eigen::MatrixXd sxx = s.topLeftCorner(2, 2);
  const Eigen::MatrixXd szx = s.bottomLeftCorner(2, 2);
  const Eigen::MatrixXd gain = szx * sxx.inverse();
  const Eigen::VectorXd mean = mu.tail(2) + gain * (x - mu.head(2));
  const Eigen::MatrixXd cov = s.bottomRightCorner(2, 2) - gain * szx.transpose();

  const int k = 200000;
  Rng rng(1234);
  const RowMatrixXd zs = cg.sample(rng, k, x);
  ASSERT_EQ(zs.rows(), k);
  ASSERT_EQ(zs.cols(), 2);
  // Two independent errors of similar size add up: the fit's (regression
  // error of the mean grows by 1 + Mahalanobis² of x) and the sampling one.
  const Eigen::VectorXd dx = x - mu.head(2);
  const double mahal2 = dx.dot(sxx.ldlt().solve(dx));
  expect_moments(sample_mean(zs), sample_cov(zs), mean, cov, k, 2.0 + mahal2);
}

TEST(DensityTest, InvalidArgumentsThrow) {
  const Eigen::MatrixXd id2 = Eigen::MatrixXd::Identity(2, 2);
  Eigen::MatrixXd non_pd(2, 2);
  non_pd << 1.0, 2.0, 2.0, 1.0;
  Eigen::MatrixXd asym(2, 2);
  asym << 1.0, 0.1, 0.0, 1.0;
  Eigen::MatrixXd nan_cov = id2;
  nan_cov(1, 1) = std::numeric_limits<double>::quiet_NaN();
  const double nan = std::numeric_limits<double>::quiet_NaN();

  expect_invalid([] { StandardNormal(0); }, "dim");
  expect_invalid([&] { Gaussian(vec({0, 0}), non_pd); }, "covariance");
  expect_invalid([&] { Gaussian(vec({0, 0}), asym); }, "symmetric");
  expect_invalid([&] { Gaussian(vec({0, 0, 0}), id2); }, "covariance");
  expect_invalid([&] { Gaussian(Eigen::VectorXd(), Eigen::MatrixXd()); }, "mean");
  expect_invalid([&] { Gaussian(vec({0, nan}), id2); }, "mean");
  expect_invalid([&] { Gaussian(vec({0, 0}), nan_cov); }, "covariance");
  expect_invalid([&] { Gaussian(vec({0, 0}), Eigen::MatrixXd::Zero(2, 2)); }, "positive definite");

  RowMatrixXd one_row(1, 2);
  one_row << 1.0, 2.0;
  expect_invalid([&] { Gaussian::fit(one_row); }, "at least 2 rows");
  RowMatrixXd with_nan = RowMatrixXd::Zero(3, 2);
  with_nan(1, 1) = nan;
  expect_invalid([&] { Gaussian::fit(with_nan); }, "z: expected finite");
  GaussianFitOptions bad;
  bad.min_eigenvalue_abs = 0;
  expect_invalid([&] { Gaussian::fit(RowMatrixXd::Zero(3, 2), bad); }, "min_eigenvalue_abs");
  bad = {};
  bad.min_eigenvalue_ratio = -1;
  expect_invalid([&] { Gaussian::fit(RowMatrixXd::Zero(3, 2), bad); }, "min_eigenvalue_ratio");

  const Gaussian g(vec({0, 0}), id2);
  Rng rng(1);
  expect_invalid([&] { g.sample(rng, 0); }, "k");
  expect_invalid([&] { g.sample(rng, -3); }, "k");
  expect_invalid([&] { g.sample(rng, 2, vec({1.0})); }, "pose");
  double buf[4];
  expect_invalid([&] { g.sample(rng, -1, nullptr, buf); }, "k");
  expect_invalid([&] { g.sample(rng, 1, nullptr, nullptr); }, "out");
  expect_invalid([&] { g.log_prob(nullptr, nullptr); }, "z");

  expect_invalid([&] { ConditionalGaussian(0, joint_mean4(), joint_cov4()); }, "pose_dim");
  expect_invalid([&] { ConditionalGaussian(4, joint_mean4(), joint_cov4()); }, "joint_mean");
  expect_invalid([&] { ConditionalGaussian(2, joint_mean4(), id2); }, "joint_covariance");
  Eigen::MatrixXd joint_non_pd = joint_cov4();
  joint_non_pd(0, 0) = -1;
  expect_invalid([&] { ConditionalGaussian(2, joint_mean4(), joint_non_pd); }, "joint_covariance");
  const ConditionalGaussian cg(2, joint_mean4(), joint_cov4());
  expect_invalid([&] { cg.sample(rng, 3); }, "pose");
  expect_invalid([&] { cg.sample(rng, 3, vec({1.0, 2.0, 3.0})); }, "pose");
  expect_invalid([&] { cg.sample(rng, 3, vec({1.0, nan})); }, "pose");
  expect_invalid([&] { cg.sample(rng, 1, nullptr, buf); }, "pose");
  expect_invalid([&] { cg.sample(rng, 0, vec({1.0, 2.0})); }, "k");
  const double z2[] = {0.0, 0.0};
  expect_invalid([&] { cg.log_prob(z2, nullptr); }, "pose");
  expect_invalid([&] { cg.conditional_mean(vec({1.0})); }, "pose");
  expect_invalid(
      [&] { ConditionalGaussian::fit(RowMatrixXd::Zero(3, 2), RowMatrixXd::Zero(4, 2)); }, "rows");
  expect_invalid(
      [&] { ConditionalGaussian::fit(RowMatrixXd::Zero(1, 2), RowMatrixXd::Zero(1, 2)); }, "poses");
  expect_invalid(
      [&] { ConditionalGaussian::fit(RowMatrixXd::Zero(3, 0), RowMatrixXd::Zero(3, 2)); }, "poses");
}

TEST(DensityTest, SameSeedGivesIdenticalSamples) {
  const Gaussian g(vec({1.0, -2.0, 0.5}), correlated_cov3());
  const ConditionalGaussian cg(2, joint_mean4(), joint_cov4());
  const StandardNormal sn(3);
  const Eigen::VectorXd x = vec({0.1, 0.2});
  for (const LatentDensity* d : std::vector<const LatentDensity*>{&sn, &g, &cg}) {
    const Eigen::VectorXd pose = d->conditional() ? x : Eigen::VectorXd();
    Rng a(42), b(42), c(43);
    const RowMatrixXd sa = d->sample(a, 50, pose);
    const RowMatrixXd sb = d->sample(b, 50, pose);
    const RowMatrixXd sc = d->sample(c, 50, pose);
    EXPECT_EQ(sa, sb) << density_kind_name(d->kind());
    EXPECT_NE(sa, sc) << density_kind_name(d->kind());
    // The raw form writes the same values as the checked one.
    Rng e(42);
    std::vector<double> raw(50 * d->dim());
    d->sample(e, 50, d->conditional() ? x.data() : nullptr, raw.data());
    EXPECT_EQ(Eigen::Map<const RowMatrixXd>(raw.data(), 50, d->dim()), sa)
        << density_kind_name(d->kind());
  }
}

TEST(DensityTest, CloneBehavesIdentically) {
  const Gaussian g(vec({1.0, -2.0, 0.5}), correlated_cov3());
  const ConditionalGaussian cg(2, joint_mean4(), joint_cov4());
  const StandardNormal sn(2);
  const Eigen::VectorXd x = vec({-0.3, 0.9});
  for (const LatentDensity* d : std::vector<const LatentDensity*>{&sn, &g, &cg}) {
    const std::unique_ptr<LatentDensity> copy = d->clone();
    ASSERT_NE(copy.get(), d);
    EXPECT_EQ(copy->kind(), d->kind());
    EXPECT_EQ(copy->dim(), d->dim());
    EXPECT_EQ(copy->pose_dim(), d->pose_dim());
    const Eigen::VectorXd pose = d->conditional() ? x : Eigen::VectorXd();
    Rng a(8), b(8);
    const RowMatrixXd sa = d->sample(a, 20, pose);
    const RowMatrixXd sb = copy->sample(b, 20, pose);
    EXPECT_EQ(sa, sb) << density_kind_name(d->kind());
    const double* p = d->conditional() ? x.data() : nullptr;
    for (int r = 0; r < sa.rows(); ++r) {
      EXPECT_EQ(d->log_prob(sa.row(r).data(), p), copy->log_prob(sa.row(r).data(), p));
    }
  }
}

TEST(DensityTest, RawSampleWithZeroDrawsWritesNothing) {
  const Gaussian g(vec({0.0}), Eigen::MatrixXd::Identity(1, 1));
  Rng rng(3);
  double sentinel = 7.0;
  g.sample(rng, 0, nullptr, &sentinel);
  EXPECT_EQ(sentinel, 7.0);
}

}  // namespace
}  // namespace innik
