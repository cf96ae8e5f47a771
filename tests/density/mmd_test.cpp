#include "innik/density/mmd.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gradient_checker.hpp"
#include "innik/core/random.hpp"

namespace innik {
namespace {

using ::testing::StartsWith;

constexpr MmdEstimator kEstimators[] = {MmdEstimator::kBiased, MmdEstimator::kUnbiased};

// rows×cols standard normal draws, shifted by `shift` in every coordinate.
RowMatrixXd normal_sample(Rng& rng, int rows, int cols, double shift = 0.0) {
  RowMatrixXd s(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) s(i, j) = rng.normal() + shift;
  return s;
}

// The estimators written out pair by pair from the definitions, with the
// differences formed directly (no GEMM trick).
double direct_mmd2(const RowMatrixXd& X, const RowMatrixXd& Y, const std::vector<double>& widths_sq,
                   MmdEstimator est) {
  auto k = [&](auto a, auto b) {
    double r2 = 0;
    for (Eigen::Index c = 0; c < a.size(); ++c) r2 += (a[c] - b[c]) * (a[c] - b[c]);
    double sum = 0;
    for (double h2 : widths_sq) sum += h2 / (h2 + r2);
    return sum;
  };
  const bool unbiased = est == MmdEstimator::kUnbiased;
  const double n = double(X.rows()), m = double(Y.rows());
  double s_xx = 0, s_yy = 0, s_xy = 0;
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    for (Eigen::Index j = 0; j < X.rows(); ++j)
      if (!unbiased || i != j) s_xx += k(X.row(i), X.row(j));
  for (Eigen::Index i = 0; i < Y.rows(); ++i)
    for (Eigen::Index j = 0; j < Y.rows(); ++j)
      if (!unbiased || i != j) s_yy += k(Y.row(i), Y.row(j));
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    for (Eigen::Index j = 0; j < Y.rows(); ++j) s_xy += k(X.row(i), Y.row(j));
  const double c_xx = unbiased ? 1 / (n * (n - 1)) : 1 / (n * n);
  const double c_yy = unbiased ? 1 / (m * (m - 1)) : 1 / (m * m);
  return c_xx * s_xx + c_yy * s_yy - 2 * s_xy / (n * m);
}

double relative_diff(double a, double b) {
  return std::abs(a - b) / std::max({std::abs(a), std::abs(b), 1e-300});
}

TEST(Mmd, EstimatorNamesRoundTrip) {
  for (MmdEstimator est : kEstimators)
    EXPECT_EQ(mmd_estimator_from_name(mmd_estimator_name(est)), est);
  EXPECT_STREQ(mmd_estimator_name(MmdEstimator::kBiased), "biased");
  EXPECT_STREQ(mmd_estimator_name(MmdEstimator::kUnbiased), "unbiased");
  try {
    mmd_estimator_from_name("gaussian");
    FAIL() << "expected invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), StartsWith("estimator:"));
  }
}

TEST(Mmd, WidthConstantsArePositive) {
  for (const auto* widths : {&kBackwardMmdWidths, &kLatentMmdWidths, &kArdizzoneToyCodeWidths}) {
    ASSERT_EQ(widths->size(), 3u);
    for (double h2 : *widths) EXPECT_GT(h2, 0);
  }
  EXPECT_DOUBLE_EQ(kArdizzoneToyCodeWidths[0], 0.0025);
}

// Both estimators against the pair-by-pair definition, including samples far
// from the origin (where the GEMM trick alone would cancel badly) and n ≠ m.
TEST(Mmd, MatchesDirectEvaluation) {
  Rng rng(3);
  struct Case {
    int n, m, d;
    double offset, shift;
    const std::vector<double>* widths;
  };
  const Case cases[] = {{37, 29, 3, 0.0, 0.3, &kBackwardMmdWidths},
                        {20, 20, 2, 0.0, 0.0, &kLatentMmdWidths},
                        {25, 31, 4, 50.0, 0.5, &kBackwardMmdWidths},
                        {2, 3, 1, -7.0, 1.0, &kArdizzoneToyCodeWidths}};
  MmdWorkspace<double> ws;
  for (const Case& c : cases) {
    const RowMatrixXd X = normal_sample(rng, c.n, c.d, c.offset);
    const RowMatrixXd Y = normal_sample(rng, c.m, c.d, c.offset + c.shift);
    for (MmdEstimator est : kEstimators) {
      const double expected = direct_mmd2(X, Y, *c.widths, est);
      const double got = mmd2<double>(X, Y, *c.widths, est, ws);
      EXPECT_LT(relative_diff(got, expected), 1e-12)
          << mmd_estimator_name(est) << " n=" << c.n << " m=" << c.m << " offset=" << c.offset
          << ": got " << got << ", expected " << expected;
      EXPECT_DOUBLE_EQ(mmd2(X, Y, *c.widths, est), got);  // convenience version
    }
  }
}

TEST(Mmd, SymmetricInTheSamplesAndBiasedIsNonNegative) {
  Rng rng(5);
  const RowMatrixXd X = normal_sample(rng, 40, 3), Y = normal_sample(rng, 33, 3, 0.2);
  for (MmdEstimator est : kEstimators)
    EXPECT_LT(
        relative_diff(mmd2(X, Y, kBackwardMmdWidths, est), mmd2(Y, X, kBackwardMmdWidths, est)),
        1e-13);
  EXPECT_GT(mmd2(X, Y, kBackwardMmdWidths, MmdEstimator::kBiased), 0);
  EXPECT_NEAR(mmd2(X, X, kBackwardMmdWidths, MmdEstimator::kBiased), 0, 1e-14);
}

// dMMD²/dX and dMMD²/dY against Richardson central differences.
TEST(Mmd, GradientsMatchFiniteDifferences) {
  Rng rng(11);
  const int n = 7, m = 9, d = 3;
  const RowMatrixXd X = normal_sample(rng, n, d), Y = normal_sample(rng, m, d, 0.4);
  for (const auto* widths : {&kBackwardMmdWidths, &kLatentMmdWidths}) {
    for (MmdEstimator est : kEstimators) {
      MmdWorkspace<double> ws;
      RowMatrixXd gx(n, d), gy(m, d);
      gx.setConstant(std::numeric_limits<double>::quiet_NaN());  // must be overwritten
      gy.setConstant(std::numeric_limits<double>::quiet_NaN());
      RowMatRef<double> gx_ref(gx), gy_ref(gy);
      mmd2<double>(X, Y, *widths, est, ws, &gx_ref, &gy_ref);

      auto f_x = [&](const Eigen::VectorXd& v) {
        MmdWorkspace<double> w;
        const RowMatrixXd Xp = Eigen::Map<const RowMatrixXd>(v.data(), n, d);
        return mmd2<double>(Xp, Y, *widths, est, w);
      };
      auto f_y = [&](const Eigen::VectorXd& v) {
        MmdWorkspace<double> w;
        const RowMatrixXd Yp = Eigen::Map<const RowMatrixXd>(v.data(), m, d);
        return mmd2<double>(X, Yp, *widths, est, w);
      };
      const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(X.data(), n * d);
      const Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(Y.data(), m * d);
      const auto rx =
          testing::check_gradient(f_x, x, Eigen::Map<const Eigen::VectorXd>(gx.data(), n * d));
      const auto ry =
          testing::check_gradient(f_y, y, Eigen::Map<const Eigen::VectorXd>(gy.data(), m * d));
      EXPECT_LT(rx.max_relative_error, 1e-6) << mmd_estimator_name(est) << " dX: " << rx.report();
      EXPECT_LT(ry.max_relative_error, 1e-6) << mmd_estimator_name(est) << " dY: " << ry.report();
    }
  }
}

// One gradient alone equals the same gradient computed with the other, and
// the gradient may overwrite its own sample.
TEST(Mmd, GradientsAloneAndAliased) {
  Rng rng(13);
  const int n = 12, m = 10, d = 2;
  const RowMatrixXd X = normal_sample(rng, n, d), Y = normal_sample(rng, m, d, -0.3);
  MmdWorkspace<double> ws;
  RowMatrixXd gx(n, d), gy(m, d);
  RowMatRef<double> gx_ref(gx), gy_ref(gy);
  const double v =
      mmd2<double>(X, Y, kBackwardMmdWidths, MmdEstimator::kUnbiased, ws, &gx_ref, &gy_ref);

  RowMatrixXd gx_only(n, d), gy_only(m, d);
  RowMatRef<double> gx_only_ref(gx_only), gy_only_ref(gy_only);
  EXPECT_EQ(mmd2<double>(X, Y, kBackwardMmdWidths, MmdEstimator::kUnbiased, ws, &gx_only_ref), v);
  EXPECT_EQ(
      mmd2<double>(X, Y, kBackwardMmdWidths, MmdEstimator::kUnbiased, ws, nullptr, &gy_only_ref),
      v);
  EXPECT_EQ(mmd2<double>(X, Y, kBackwardMmdWidths, MmdEstimator::kUnbiased, ws), v);
  EXPECT_TRUE(gx_only.isApprox(gx, 1e-14));
  EXPECT_TRUE(gy_only.isApprox(gy, 1e-14));

  RowMatrixXd x_then_gx = X, y_then_gy = Y;
  RowMatRef<double> ax(x_then_gx), ay(y_then_gy);
  EXPECT_EQ(
      mmd2<double>(x_then_gx, y_then_gy, kBackwardMmdWidths, MmdEstimator::kUnbiased, ws, &ax, &ay),
      v);
  EXPECT_TRUE(x_then_gx.isApprox(gx, 1e-14));
  EXPECT_TRUE(y_then_gy.isApprox(gy, 1e-14));
}

// A workspace reused across changing sizes gives what a fresh one gives.
TEST(Mmd, WorkspaceReuseAcrossSizes) {
  Rng rng(17);
  MmdWorkspace<double> ws;
  for (int round = 0; round < 2; ++round) {
    for (int n : {5, 9, 3}) {
      const int m = 12 - n, d = 2;
      const RowMatrixXd X = normal_sample(rng, n, d), Y = normal_sample(rng, m, d, 0.1);
      RowMatrixXd gx(n, d), gx_fresh(n, d);
      RowMatRef<double> gx_ref(gx), gx_fresh_ref(gx_fresh);
      MmdWorkspace<double> fresh;
      const double v = mmd2<double>(X, Y, kLatentMmdWidths, MmdEstimator::kBiased, ws, &gx_ref);
      const double v_fresh =
          mmd2<double>(X, Y, kLatentMmdWidths, MmdEstimator::kBiased, fresh, &gx_fresh_ref);
      EXPECT_EQ(v, v_fresh);
      EXPECT_EQ(gx, gx_fresh);
      EXPECT_EQ(ws.kxy.rows(), n);
      EXPECT_EQ(ws.kxy.cols(), m);
    }
  }
}

// Statistical behaviour on 2000 + 2000 draws of a 2-D standard normal, over
// 20 seeds: the spread σ of the unbiased estimate under P = Q is measured,
// not assumed; the estimate is centred on 0 (each one within 5σ, their mean
// within 5σ/√20), while a mean shift of 0.5 in both coordinates is far outside
// that spread (> 10σ). The biased estimate exceeds the unbiased one for
// same-distribution samples (by (#widths − mean off-diagonal k)/n for each of
// the two samples, always positive).
TEST(Mmd, UnbiasedIsCentredOnZeroAndDetectsAShift) {
  const int n = 2000, d = 2, seeds = 20;
  const std::vector<double>& widths = kBackwardMmdWidths;
  MmdWorkspace<double> ws;
  std::vector<double> same, shifted;
  for (int s = 0; s < seeds; ++s) {
    Rng rng(derive_seed(2024, s));
    const RowMatrixXd X = normal_sample(rng, n, d);
    const RowMatrixXd Y = normal_sample(rng, n, d);
    const RowMatrixXd Z = normal_sample(rng, n, d, 0.5);
    same.push_back(mmd2<double>(X, Y, widths, MmdEstimator::kUnbiased, ws));
    const double biased = mmd2<double>(X, Y, widths, MmdEstimator::kBiased, ws);
    EXPECT_GT(biased - same.back(), 0) << "seed " << s;
    shifted.push_back(mmd2<double>(X, Z, widths, MmdEstimator::kUnbiased, ws));
  }
  double mean = 0;
  for (double v : same) mean += v;
  mean /= seeds;
  double var = 0;
  for (double v : same) var += (v - mean) * (v - mean);
  const double sigma = std::sqrt(var / (seeds - 1));
  ASSERT_GT(sigma, 0);
  EXPECT_LT(std::abs(mean), 5 * sigma / std::sqrt(double(seeds)))
      << "mean " << mean << ", sigma " << sigma;
  for (int s = 0; s < seeds; ++s) {
    EXPECT_LT(std::abs(same[s]), 5 * sigma) << "seed " << s;
    EXPECT_GT(shifted[s], 10 * sigma) << "seed " << s << ", sigma " << sigma;
  }
}

// The float instantiation (training) agrees with double to 1e-4, value and
// gradients.
TEST(Mmd, FloatAgreesWithDouble) {
  Rng rng(19);
  const int n = 300, m = 250, d = 4;
  const RowMatrixXd X = normal_sample(rng, n, d, 1.0), Y = normal_sample(rng, m, d, 1.4);
  const RowMat<float> Xf = X.cast<float>(), Yf = Y.cast<float>();
  for (MmdEstimator est : kEstimators) {
    MmdWorkspace<double> wd;
    MmdWorkspace<float> wf;
    RowMatrixXd gx(n, d), gy(m, d);
    RowMat<float> gxf(n, d), gyf(m, d);
    RowMatRef<double> gx_ref(gx), gy_ref(gy);
    RowMatRef<float> gxf_ref(gxf), gyf_ref(gyf);
    const double vd = mmd2<double>(X, Y, kBackwardMmdWidths, est, wd, &gx_ref, &gy_ref);
    const float vf = mmd2<float>(Xf, Yf, kBackwardMmdWidths, est, wf, &gxf_ref, &gyf_ref);
    EXPECT_LT(relative_diff(vf, vd), 1e-4) << mmd_estimator_name(est) << ": " << vf << " vs " << vd;
    EXPECT_LT((gxf.cast<double>() - gx).norm() / gx.norm(), 1e-4) << mmd_estimator_name(est);
    EXPECT_LT((gyf.cast<double>() - gy).norm() / gy.norm(), 1e-4) << mmd_estimator_name(est);
  }
}

void expect_invalid(const std::function<void()>& call, const std::string& prefix) {
  try {
    call();
    ADD_FAILURE() << "expected invalid_argument starting with " << prefix;
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), StartsWith(prefix));
  }
}

TEST(Mmd, InvalidArgumentsNameTheArgument) {
  Rng rng(23);
  const RowMatrixXd X = normal_sample(rng, 5, 2), Y = normal_sample(rng, 6, 2);
  const RowMatrixXd Y3 = normal_sample(rng, 6, 3), one = normal_sample(rng, 1, 2);
  const RowMatrixXd empty(0, 2), no_cols(5, 0);
  const auto& w = kBackwardMmdWidths;
  const auto biased = MmdEstimator::kBiased, unbiased = MmdEstimator::kUnbiased;
  expect_invalid([&] { mmd2(X, Y3, w, biased); }, "Y:");
  expect_invalid([&] { mmd2(no_cols, no_cols, w, biased); }, "X:");
  expect_invalid([&] { mmd2(X, Y, {}, biased); }, "widths_sq:");
  expect_invalid([&] { mmd2(X, Y, {0.2, 0.0}, biased); }, "widths_sq:");
  expect_invalid([&] { mmd2(X, Y, {-1.0}, unbiased); }, "widths_sq:");
  expect_invalid([&] { mmd2(X, Y, {std::nan("")}, unbiased); }, "widths_sq:");
  expect_invalid([&] { mmd2(X, Y, {INFINITY}, unbiased); }, "widths_sq:");
  expect_invalid([&] { mmd2(one, Y, w, unbiased); }, "X:");
  expect_invalid([&] { mmd2(X, one, w, unbiased); }, "Y:");
  expect_invalid([&] { mmd2(empty, Y, w, biased); }, "X:");
  expect_invalid([&] { mmd2(X, empty, w, biased); }, "Y:");
  expect_invalid([&] { mmd2(X, Y, w, static_cast<MmdEstimator>(7)); }, "est:");
  // One draw per sample is fine for the V-statistic.
  EXPECT_NO_THROW(mmd2(one, one, w, biased));

  MmdWorkspace<double> ws;
  RowMatrixXd bad_x(4, 2), bad_y(6, 1);
  RowMatRef<double> bad_x_ref(bad_x), bad_y_ref(bad_y);
  expect_invalid([&] { mmd2<double>(X, Y, w, biased, ws, &bad_x_ref); }, "d_X:");
  expect_invalid([&] { mmd2<double>(X, Y, w, biased, ws, nullptr, &bad_y_ref); }, "d_Y:");
}

}  // namespace
}  // namespace innik
