#include "innik/density/gaussian_mixture.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "expect_invalid.hpp"

// Counts operator new calls (std::vector, std::string, make_unique...) so
// that a test can assert that sample() allocates nothing. Eigen's own
// buffers use malloc directly; the sampling code has none (only std::array).
std::atomic<long> g_new_calls{0};

void* operator new(std::size_t size) {
  ++g_new_calls;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
// Out of line, so that GCC does not see free() applied to operator new's
// result after inlining (-Wmismatched-new-delete; here both sides are malloc).
[[gnu::noinline]] void release(void* p) noexcept { std::free(p); }
void operator delete(void* p) noexcept { release(p); }
void operator delete(void* p, std::size_t) noexcept { release(p); }

namespace innik {
namespace {

using innik::testing::expect_invalid;

constexpr double kPi = 3.14159265358979323846;

Eigen::MatrixXd mat2(double a, double b, double c) {
  Eigen::MatrixXd m(2, 2);
  m << a, b, b, c;
  return m;
}

// Three well separated 2-D components with correlated covariances.
GaussianMixture known_mixture() {
  return GaussianMixture(Eigen::Vector3d(0.5, 0.3, 0.2),
                         {Eigen::Vector2d(0, 0), Eigen::Vector2d(6, 1), Eigen::Vector2d(1, 7)},
                         {mat2(1.0, 0.5, 0.8), mat2(0.5, -0.2, 0.3), mat2(0.7, 0.0, 1.2)});
}

RowMatrixXd sample_moments_cov(const RowMatrixXd& x, Eigen::VectorXd* mean) {
  *mean = x.colwise().mean().transpose();
  const RowMatrixXd c = x.rowwise() - mean->transpose();
  return (c.transpose() * c) / static_cast<double>(x.rows() - 1);
}

// Density of N(mean, cov) at x, written out from the formula.
double normal_pdf(const Eigen::VectorXd& x, const Eigen::VectorXd& mean,
                  const Eigen::MatrixXd& cov) {
  const Eigen::VectorXd r = x - mean;
  const double q = r.dot(cov.inverse() * r);
  return std::exp(-0.5 * q) /
         std::sqrt(std::pow(2 * kPi, static_cast<double>(x.size())) * cov.determinant());
}

// ------------------------------------------------------------- EM recovery

// N = 30000 draws. Standard errors: weight sqrt(w(1-w)/N) <= 0.0029;
// mean coordinate sqrt(σ²/(N w)) <= sqrt(1.2/6000) = 0.014; covariance
// entry about σ² sqrt(2/(N w)) <= 1.2 * 0.018 = 0.022. The tolerances below
// are about 4 standard errors; the components are >= 6 standard deviations
// apart, so their overlap adds nothing measurable.
TEST(GaussianMixtureFit, RecoversAKnownThreeComponentMixture) {
  const GaussianMixture truth = known_mixture();
  Rng rng(2024);
  const RowMatrixXd x = truth.sample(rng, 30000);
  GaussianMixtureFitOptions options;
  options.seed = 7;
  GaussianMixtureFitReport report;
  const GaussianMixture fit = GaussianMixture::fit(x, 3, options, &report);
  ASSERT_EQ(fit.components(), 3);
  EXPECT_TRUE(report.converged) << report.message;
  EXPECT_EQ(report.samples, 30000);
  EXPECT_EQ(report.components, 3);
  EXPECT_GT(report.iterations, 0);
  for (int t = 0; t < 3; ++t) {
    // The fitted component nearest the true mean (components come in any order).
    int best = 0;
    for (int c = 1; c < 3; ++c) {
      if ((fit.component(c).mean() - truth.component(t).mean()).norm() <
          (fit.component(best).mean() - truth.component(t).mean()).norm()) {
        best = c;
      }
    }
    SCOPED_TRACE(t);
    EXPECT_NEAR(fit.weights()[best], truth.weights()[t], 0.012);
    EXPECT_LT((fit.component(best).mean() - truth.component(t).mean()).cwiseAbs().maxCoeff(), 0.06);
    EXPECT_LT(
        (fit.component(best).covariance() - truth.component(t).covariance()).cwiseAbs().maxCoeff(),
        0.09);
  }
  EXPECT_NEAR(fit.weights().sum(), 1.0, 1e-12);
  // The fit's mean log-likelihood is at least the truth's (EM maximises it
  // on this sample) and close to it.
  double truth_ll = 0;
  for (Eigen::Index i = 0; i < x.rows(); ++i) truth_ll += truth.log_prob(x.row(i).data(), nullptr);
  truth_ll /= static_cast<double>(x.rows());
  EXPECT_GE(report.log_likelihood, truth_ll - 1e-9);
  EXPECT_LT(report.log_likelihood, truth_ll + 0.01);
}

TEST(GaussianMixtureFit, BicChoosesThreeComponents) {
  Rng rng(5);
  const RowMatrixXd x = known_mixture().sample(rng, 6000);
  GaussianMixtureFitOptions options;
  options.max_components = 6;
  GaussianMixtureFitReport report;
  const GaussianMixture fit = GaussianMixture::fit_best(x, options, &report);
  EXPECT_EQ(fit.components(), 3) << report.message;
  EXPECT_EQ(report.candidate_components, (std::vector<int>{1, 2, 3, 4, 5, 6}));
  ASSERT_EQ(report.candidate_bic.size(), 6u);
  // Far worse with too few components.
  EXPECT_GT(report.candidate_bic[1], report.candidate_bic[2] + 1000);
  EXPECT_EQ(report.bic, report.candidate_bic[2]);
}

TEST(GaussianMixtureFit, SameSeedSameMixture) {
  Rng rng(9);
  const RowMatrixXd x = known_mixture().sample(rng, 2000);
  GaussianMixtureFitOptions options;
  options.seed = 3;
  const GaussianMixture a = GaussianMixture::fit(x, 4, options);
  const GaussianMixture b = GaussianMixture::fit(x, 4, options);
  EXPECT_EQ(a.weights(), b.weights());
  for (int c = 0; c < 4; ++c) EXPECT_EQ(a.component(c).covariance(), b.component(c).covariance());
}

// Four copies of one point: every covariance collapses and must be floored.
TEST(GaussianMixtureFit, RegularisesCollapsedComponents) {
  RowMatrixXd x(8, 2);
  x << 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 2, 1, 1, 2, 2, 2;
  GaussianMixtureFitReport report;
  const GaussianMixture fit = GaussianMixture::fit(x, 2, {}, &report);
  EXPECT_GT(report.regularized_components, 0) << report.message;
  // Floored at 1e-6 of the data's largest eigenvalue, not at 0: finite.
  EXPECT_TRUE(std::isfinite(fit.log_prob(x.row(0).data(), nullptr)));
  EXPECT_TRUE(std::isfinite(fit.log_prob(x.row(4).data(), nullptr)));
}

TEST(GaussianMixtureFit, RefusesBadInput) {
  Rng rng(1);
  const RowMatrixXd x = known_mixture().sample(rng, 20);
  expect_invalid([&] { GaussianMixture::fit(x, 0); }, "components");
  expect_invalid([&] { GaussianMixture::fit(x, -2); }, "components");
  expect_invalid([&] { GaussianMixture::fit(x, 21); }, "components");
  expect_invalid([&] { GaussianMixture::fit(x, 65); }, "components");
  RowMatrixXd bad = x;
  bad(3, 1) = std::numeric_limits<double>::quiet_NaN();
  expect_invalid([&] { GaussianMixture::fit(bad, 2); }, "z");
  bad(3, 1) = std::numeric_limits<double>::infinity();
  expect_invalid([&] { GaussianMixture::fit_best(bad); }, "z");
  expect_invalid([&] { GaussianMixture::fit(x.topRows(1), 1); }, "z");
  GaussianMixtureFitOptions options;
  options.tolerance = -1;
  expect_invalid([&] { GaussianMixture::fit(x, 2, options); }, "tolerance");
  options = {};
  options.max_iterations = 0;
  expect_invalid([&] { GaussianMixture::fit(x, 2, options); }, "max_iterations");
  options = {};
  options.max_components = 0;
  expect_invalid([&] { GaussianMixture::fit_best(x, options); }, "max_components");
  const RowMatrixXd poses = x.leftCols(1);
  expect_invalid([&] { ConditionalGaussianMixture::fit(poses, x.topRows(19), 2); }, "z");
  bad = poses;
  bad(0, 0) = std::numeric_limits<double>::quiet_NaN();
  expect_invalid([&] { ConditionalGaussianMixture::fit(bad, x, 2); }, "poses");
  expect_invalid([&] { ConditionalGaussianMixture::fit(poses, x, 0); }, "components");
}

TEST(GaussianMixture, RefusesBadParameters) {
  const std::vector<Eigen::VectorXd> means = {Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 1)};
  const std::vector<Eigen::MatrixXd> covs = {mat2(1, 0, 1), mat2(1, 0, 1)};
  expect_invalid([&] { GaussianMixture(Eigen::Vector2d(0.5, 0.6), means, covs); }, "weights");
  expect_invalid([&] { GaussianMixture(Eigen::Vector2d(1.0, 0.0), means, covs); }, "weights");
  expect_invalid([&] { GaussianMixture(Eigen::VectorXd(0), {}, {}); }, "weights");
  expect_invalid([&] { GaussianMixture(Eigen::Vector3d(0.2, 0.3, 0.5), means, covs); }, "means");
  expect_invalid(
      [&] {
        GaussianMixture(Eigen::Vector2d(0.5, 0.5), means, {mat2(1, 0, 1), mat2(1, 2, 1)});
      },
      "covariances: component 1");
  expect_invalid(
      [&] {
        GaussianMixture(Eigen::Vector2d(0.5, 0.5),
                        {Eigen::Vector2d(0, 0), Eigen::Vector3d(0, 0, 0)}, covs);
      },
      "means: component 1");
  expect_invalid([&] { ConditionalGaussianMixture(0, Eigen::Vector2d(0.5, 0.5), means, covs); },
                 "pose_dim");
  expect_invalid(
      [&] {
        ConditionalGaussianMixture(1, Eigen::Vector2d(0.5, 0.5), means,
                                   {mat2(1, 0, 1), mat2(1, 1.5, 1)});
      },
      "joint_covariances: component 1");
}

// --------------------------------------------------------------- log_prob

TEST(GaussianMixture, LogProbMatchesTheFormula) {
  const GaussianMixture mix = known_mixture();
  for (const Eigen::Vector2d& z :
       {Eigen::Vector2d(0.3, -0.2), Eigen::Vector2d(3.0, 4.0), Eigen::Vector2d(6.5, 1.2)}) {
    double p = 0;
    for (int c = 0; c < 3; ++c) {
      p += mix.weights()[c] * normal_pdf(z, mix.component(c).mean(), mix.component(c).covariance());
    }
    EXPECT_NEAR(mix.log_prob(z.data(), nullptr), std::log(p), 1e-12);
  }
  // Far out in the tail the plain sum underflows; log-sum-exp does not.
  const Eigen::Vector2d far(200, -300);
  EXPECT_TRUE(std::isfinite(mix.log_prob(far.data(), nullptr)));
  EXPECT_LT(mix.log_prob(far.data(), nullptr), -1e4);
}

TEST(GaussianMixture, SamplesHaveTheMixtureMoments) {
  const GaussianMixture mix = known_mixture();
  Rng rng(12);
  const RowMatrixXd x = mix.sample(rng, 40000);
  Eigen::VectorXd mean;
  const RowMatrixXd cov = sample_moments_cov(x, &mean);
  Eigen::Vector2d expected_mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d second = Eigen::Matrix2d::Zero();
  for (int c = 0; c < 3; ++c) {
    const Eigen::VectorXd& m = mix.component(c).mean();
    expected_mean += mix.weights()[c] * m;
    second += mix.weights()[c] * (mix.component(c).covariance() + m * m.transpose());
  }
  const Eigen::Matrix2d expected_cov = second - expected_mean * expected_mean.transpose();
  // Variances up to ~9: mean SE <= 3/200 = 0.015; covariance SE ~ 9 * 0.007.
  EXPECT_LT((mean - expected_mean).cwiseAbs().maxCoeff(), 0.06);
  EXPECT_LT((cov - expected_cov).cwiseAbs().maxCoeff(), 0.25);
}

// ------------------------------------------------------------- conditional

// A 2-component joint over [x (2), z (2)]. Component k's conditional is
// N(μ_z + S_zx S_xx⁻¹ (x − μ_x), S_zz − S_zx S_xx⁻¹ S_xz) and its weight
// ∝ π_k N(x; μ_x, S_xx).
struct JointComponent {
  Eigen::VectorXd mean;
  Eigen::MatrixXd cov;
};

std::vector<JointComponent> joint_components() {
  Eigen::MatrixXd a(4, 4), b(4, 4);
  a << 1.0, 0.2, 0.5, -0.1,  //
      0.2, 0.8, 0.1, 0.3,    //
      0.5, 0.1, 0.9, 0.2,    //
      -0.1, 0.3, 0.2, 0.7;
  b << 0.6, -0.1, -0.3, 0.0,  //
      -0.1, 1.1, 0.2, -0.4,   //
      -0.3, 0.2, 0.8, 0.1,    //
      0.0, -0.4, 0.1, 0.9;
  Eigen::VectorXd ma(4), mb(4);
  ma << 0.0, 0.0, 1.0, -1.0;
  mb << 1.5, 0.5, -8.0, 2.0;
  return {{ma, a}, {mb, b}};
}

TEST(ConditionalGaussianMixture, RecoversTheAnalyticConditional) {
  const std::vector<JointComponent> parts = joint_components();
  const Eigen::Vector2d pi(0.4, 0.6);
  const ConditionalGaussianMixture mix(2, pi, {parts[0].mean, parts[1].mean},
                                       {parts[0].cov, parts[1].cov});
  ASSERT_EQ(mix.dim(), 2);
  ASSERT_EQ(mix.pose_dim(), 2);
  const Eigen::Vector2d x(0.8, 0.2);

  // Analytic weights and component conditionals.
  Eigen::Vector2d w;
  std::vector<Eigen::VectorXd> cond_mean(2);
  std::vector<Eigen::MatrixXd> cond_cov(2);
  for (int k = 0; k < 2; ++k) {
    const Eigen::MatrixXd s_xx = parts[k].cov.topLeftCorner(2, 2);
    const Eigen::MatrixXd s_zx = parts[k].cov.bottomLeftCorner(2, 2);
    const Eigen::MatrixXd s_zz = parts[k].cov.bottomRightCorner(2, 2);
    w[k] = pi[k] * normal_pdf(x, parts[k].mean.head(2), s_xx);
    cond_mean[k] = parts[k].mean.tail(2) + s_zx * s_xx.inverse() * (x - parts[k].mean.head(2));
    cond_cov[k] = s_zz - s_zx * s_xx.inverse() * s_zx.transpose();
  }
  w /= w.sum();
  ASSERT_GT(w.minCoeff(), 0.2) << "the pose should mix both components";
  EXPECT_LT((mix.conditional_weights(x) - w).cwiseAbs().maxCoeff(), 1e-12);

  // log p(z | x) against the formula.
  for (const Eigen::Vector2d& z : {Eigen::Vector2d(0.5, -0.5), Eigen::Vector2d(-1.5, 1.5)}) {
    const double p = w[0] * normal_pdf(z, cond_mean[0], cond_cov[0]) +
                     w[1] * normal_pdf(z, cond_mean[1], cond_cov[1]);
    EXPECT_NEAR(mix.log_prob(z.data(), x.data()), std::log(p), 1e-12);
  }

  // Draws: the share on each component's side and the moments. The two
  // conditional means are far apart along z0 (separated by the midpoint),
  // so the share below it estimates w[0] (SE sqrt(w0 w1 / N) = 0.0024).
  Rng rng(31);
  const int n = 40000;
  const RowMatrixXd z = mix.sample(rng, n, x);
  const double mid = 0.5 * (cond_mean[0][0] + cond_mean[1][0]);
  ASSERT_GT(std::abs(cond_mean[0][0] - cond_mean[1][0]),
            8 * std::sqrt(std::max(cond_cov[0](0, 0), cond_cov[1](0, 0))));
  const double below = (z.col(0).array() < mid).cast<double>().mean();
  EXPECT_NEAR(below, cond_mean[0][0] < mid ? w[0] : w[1], 0.01);

  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d second = Eigen::Matrix2d::Zero();
  for (int k = 0; k < 2; ++k) {
    mean += w[k] * cond_mean[k];
    second += w[k] * (cond_cov[k] + cond_mean[k] * cond_mean[k].transpose());
  }
  const Eigen::Matrix2d cov = second - mean * mean.transpose();
  Eigen::VectorXd sample_mean;
  const RowMatrixXd sample_cov = sample_moments_cov(z, &sample_mean);
  // Variances up to ~17 (the z0 modes lie ~9 apart): mean SE <= 0.02, covariance SE
  // about 17 * sqrt(2 / N) = 0.12.
  EXPECT_LT((sample_mean - mean).cwiseAbs().maxCoeff(), 0.09);
  EXPECT_LT((sample_cov - cov).cwiseAbs().maxCoeff(), 0.45);
}

// EM over the joint, then conditioning, recovers the conditional weights of
// a known joint (N = 30000 joint draws; weights to 0.03).
TEST(ConditionalGaussianMixture, FitRecoversConditionalWeights) {
  const std::vector<JointComponent> parts = joint_components();
  const GaussianMixture joint(Eigen::Vector2d(0.4, 0.6), {parts[0].mean, parts[1].mean},
                              {parts[0].cov, parts[1].cov});
  const ConditionalGaussianMixture truth(2, joint.weights(), {parts[0].mean, parts[1].mean},
                                         {parts[0].cov, parts[1].cov});
  Rng rng(8);
  const RowMatrixXd xz = joint.sample(rng, 30000);
  const ConditionalGaussianMixture fit =
      ConditionalGaussianMixture::fit(xz.leftCols(2), xz.rightCols(2), 2);
  for (const Eigen::Vector2d& x :
       {Eigen::Vector2d(0.8, 0.2), Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.5, 0.5)}) {
    const Eigen::VectorXd wt = truth.conditional_weights(x);
    Eigen::VectorXd wf = fit.conditional_weights(x);
    // Match the components by their pose mean.
    if ((fit.component(0).joint_mean().head(2) - parts[0].mean.head(2)).norm() >
        (fit.component(1).joint_mean().head(2) - parts[0].mean.head(2)).norm()) {
      std::swap(wf[0], wf[1]);
    }
    EXPECT_LT((wf - wt).cwiseAbs().maxCoeff(), 0.03) << x.transpose();
  }
}

TEST(ConditionalGaussianMixture, SampleNeedsAPose) {
  const std::vector<JointComponent> parts = joint_components();
  const ConditionalGaussianMixture mix(2, Eigen::Vector2d(0.5, 0.5), {parts[0].mean, parts[1].mean},
                                       {parts[0].cov, parts[1].cov});
  Rng rng(1);
  double out[4];
  expect_invalid([&] { mix.sample(rng, 2, nullptr, out); }, "pose");
  expect_invalid([&] { mix.sample(rng, 2, Eigen::VectorXd(1)); }, "pose");
  expect_invalid([&] { mix.conditional_weights(Eigen::Vector3d(0, 0, 0)); }, "pose");
}

TEST(GaussianMixture, SampleDoesNotAllocate) {
  const GaussianMixture mix = known_mixture();
  const std::vector<JointComponent> parts = joint_components();
  const ConditionalGaussianMixture cond(
      2, Eigen::Vector2d(0.5, 0.5), {parts[0].mean, parts[1].mean}, {parts[0].cov, parts[1].cov});
  Rng rng(3);
  double out[2 * 50];
  const double pose[2] = {0.5, 0.1};
  const long before = g_new_calls.load();
  mix.sample(rng, 50, nullptr, out);
  cond.sample(rng, 50, pose, out);
  const double lp = mix.log_prob(out, nullptr) + cond.log_prob(out, pose);
  EXPECT_EQ(g_new_calls.load() - before, 0);
  EXPECT_TRUE(std::isfinite(lp));
  // The counter does count (a direct call, which cannot be elided).
  void* p = ::operator new(16);
  EXPECT_EQ(g_new_calls.load() - before, 1);
  ::operator delete(p);
}

}  // namespace
}  // namespace innik
