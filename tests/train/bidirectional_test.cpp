#include "innik/train/bidirectional.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "gradient_checker.hpp"
#include "innik/core/random.hpp"
#include "innik/data/dataset.hpp"
#include "innik/robot/kinematics.hpp"
#include "innik/robot/prior.hpp"
#include "innik/train/optim.hpp"

namespace innik {
namespace {

using innik::testing::check_gradient;
using ::testing::HasSubstr;

// MMD² written out independently of innik::mmd2, in long double so that the
// kernel sums (each O(number of widths), their difference the much smaller
// MMD²) do not cancel and add rounding noise to the central differences.
double mmd2_exact(const RowMat<double>& X, const RowMat<double>& Y,
                  const std::vector<double>& widths_sq, MmdEstimator est) {
  auto mean_kernel = [&](const RowMat<double>& A, const RowMat<double>& B, bool same) {
    long double sum = 0;
    for (Eigen::Index i = 0; i < A.rows(); ++i) {
      for (Eigen::Index j = 0; j < B.rows(); ++j) {
        if (same && i == j && est == MmdEstimator::kUnbiased) continue;
        long double r2 = 0;
        for (Eigen::Index c = 0; c < A.cols(); ++c) {
          const long double diff =
              static_cast<long double>(A(i, c)) - static_cast<long double>(B(j, c));
          r2 += diff * diff;
        }
        for (double h2 : widths_sq) sum += h2 / (h2 + r2);
      }
    }
    const long double pairs = (same && est == MmdEstimator::kUnbiased)
                                  ? static_cast<long double>(A.rows() * (A.rows() - 1))
                                  : static_cast<long double>(A.rows() * B.rows());
    return sum / pairs;
  };
  return static_cast<double>(mean_kernel(X, X, true) + mean_kernel(Y, Y, true) -
                             2 * mean_kernel(X, Y, false));
}

// A small double INN with random (non-identity) parameters, a batch of 6
// joint vectors from the paper's prior, their poses and standard-normal
// latents.
struct Problem {
  PlanarChain arm;
  Inn<double> inn;
  RowMat<double> theta, pose, noise, target, base_out;
  int n, m, d;
  // Seed 1 + dof: no subnet ReLU switches within the difference step of any
  // parameter (at seed 31 + dof one did for dof 5, and the central difference
  // straddling the kink was off by 3e-4 relative while a 1e-5 step agreed
  // with the analytic gradient to 1e-10).
  explicit Problem(int dof, Eigen::Index batch = 6)
      : arm(paper_arm(dof)), inn([dof] {
          InnConfig c;
          c.dim = dof;
          c.blocks = 3;
          c.hidden = 8;
          c.seed = 5;
          return c;
        }()) {
    n = dof;
    m = arm.pose_dim();
    d = n - m;
    Rng rng(1 + dof);
    for (auto& p : inn.params()) p = 0.2 * rng.normal();
    theta.resize(batch, n);
    for (Eigen::Index i = 0; i < theta.size(); ++i) theta.data()[i] = 0.5 * rng.normal();
    pose = arm.forward_batch(theta);
    noise.resize(batch, d);
    for (Eigen::Index i = 0; i < noise.size(); ++i) noise.data()[i] = rng.normal();
    target.resize(batch, n);
    target << pose, noise;
    base_out.resize(batch, n);
    Inn<double>::Workspace fw;
    inn.forward(theta, base_out, fw);
  }

  // The loss written out directly, as a function of the parameters. The
  // detached quantities (the g_x columns fed to the latent MMD, the latents
  // fed to the reconstruction) are held at their values under the base
  // parameters, which is what stopping their gradient means. With
  // detach = false the latent MMD sees the live g_x columns instead.
  double reference(const Eigen::VectorXd& params, const BidirectionalLossOptions& o, double scale,
                   bool detach = true) const {
    Inn<double> copy = inn;
    copy.params() = params;
    const Eigen::Index B = theta.rows();
    Inn<double>::Workspace fw, iw;
    RowMat<double> out(B, n);
    copy.forward(theta, out, fw);
    double total = o.w_forward * (out.leftCols(m) - pose).rowwise().squaredNorm().mean();
    if (o.w_latent != 0) {
      RowMat<double> sample(B, n);
      sample << (detach ? base_out : out).leftCols(m), out.rightCols(d);
      total += o.w_latent * scale * mmd2_exact(sample, target, o.latent_widths, o.estimator);
    }
    if (o.w_backward != 0) {
      RowMat<double> gen(B, n);
      copy.inverse(target, gen, iw);
      total += o.w_backward * scale * mmd2_exact(gen, theta, o.backward_widths, o.estimator);
    }
    if (o.w_reconstruction != 0) {
      RowMat<double> in(B, n), rec(B, n);
      in << pose, base_out.rightCols(d);
      copy.inverse(in, rec, iw);
      total += o.w_reconstruction * (rec - theta).rowwise().squaredNorm().mean();
    }
    return total;
  }

  Eigen::VectorXd analytic(const BidirectionalLossOptions& o, double scale,
                           BidirectionalParts* parts = nullptr) const {
    Eigen::VectorXd grad = Eigen::VectorXd::Zero(inn.num_params());
    BidirectionalWorkspace<double> ws;
    const BidirectionalParts p =
        bidirectional_loss<double>(inn, theta, pose, noise, o, scale, ws, grad.data());
    if (parts) *parts = p;
    return grad;
  }
};

BidirectionalLossOptions only(double w_forward, double w_latent, double w_backward,
                              double w_reconstruction, MmdEstimator est) {
  BidirectionalLossOptions o;
  o.w_forward = w_forward;
  o.w_latent = w_latent;
  o.w_backward = w_backward;
  o.w_reconstruction = w_reconstruction;
  o.estimator = est;
  return o;
}

// Each term alone, and all together, at unit-scale weights. The loss is
// linear in the weights (checked exactly below at the default 5/300/300), but
// the central differences are not scale free: their rounding noise is
// ~eps·|L|/h, and at weight 300 |L| reaches ~500 for these random
// parameters, i.e. ~1e-9 of noise on every entry, while a relative error of
// 1e-6 at the 1e-4 floor needs 1e-10. At unit weights |L| ~ 1–10 and the
// worst entry measured agrees to ~2e-7.
TEST(BidirectionalLoss, GradientMatchesCentralDifferences) {
  const double scale = 0.7;  // a ramp value below 1, so its placement is checked
  for (int dof : {4, 5}) {
    const Problem prob(dof);
    for (MmdEstimator est : {MmdEstimator::kBiased, MmdEstimator::kUnbiased}) {
      const std::vector<BidirectionalLossOptions> cases = {
          only(1, 0, 0, 0, est), only(0, 1, 0, 0, est),         only(0, 0, 1, 0, est),
          only(0, 0, 0, 1, est), only(5.0 / 300, 1, 1, 0, est), only(0.5, 1, 1.3, 0.7, est)};
      for (const BidirectionalLossOptions& o : cases) {
        BidirectionalParts parts;
        const Eigen::VectorXd grad = prob.analytic(o, scale, &parts);
        EXPECT_NEAR(parts.total, prob.reference(prob.inn.params(), o, scale),
                    1e-12 * std::max(1.0, std::abs(parts.total)));
        const auto result =
            check_gradient([&](const Eigen::VectorXd& p) { return prob.reference(p, o, scale); },
                           prob.inn.params(), grad, 1e-4, 1e-4);
        EXPECT_LT(result.max_relative_error, 1e-6)
            << "dof " << dof << " " << mmd_estimator_name(est) << " weights " << o.w_forward << "/"
            << o.w_latent << "/" << o.w_backward << "/" << o.w_reconstruction << ": "
            << result.report();
      }
    }
  }
}

// The gradient at the default weights 5/300/300 (plus reconstruction 2) is
// the weighted sum of the per-term gradients, the MMD terms scaled by the ramp.
TEST(BidirectionalLoss, GradientIsLinearInWeightsAndScale) {
  for (MmdEstimator est : {MmdEstimator::kBiased, MmdEstimator::kUnbiased}) {
    const Problem prob(5);
    const double scale = 0.35;
    const Eigen::VectorXd g_y = prob.analytic(only(1, 0, 0, 0, est), 1.0);
    const Eigen::VectorXd g_z = prob.analytic(only(0, 1, 0, 0, est), 1.0);
    const Eigen::VectorXd g_x = prob.analytic(only(0, 0, 1, 0, est), 1.0);
    const Eigen::VectorXd g_rec = prob.analytic(only(0, 0, 0, 1, est), 1.0);
    BidirectionalLossOptions o;
    o.w_reconstruction = 2;
    o.estimator = est;
    const Eigen::VectorXd all = prob.analytic(o, scale);
    const Eigen::VectorXd sum = 5 * g_y + 300 * scale * (g_z + g_x) + 2 * g_rec;
    EXPECT_LT((all - sum).norm(), 1e-12 * sum.norm());
  }
}

// The latent MMD must not push on the pose outputs: the gradient matches the
// detached reference (above) and not the one where g_x stays attached.
TEST(BidirectionalLoss, LatentMmdIsDetachedFromPoseOutputs) {
  const Problem prob(4);
  const BidirectionalLossOptions o = only(0, 300, 0, 0, MmdEstimator::kBiased);
  const Eigen::VectorXd grad = prob.analytic(o, 1.0);
  const auto attached =
      check_gradient([&](const Eigen::VectorXd& p) { return prob.reference(p, o, 1.0, false); },
                     prob.inn.params(), grad, 1e-4, 1e-4);
  EXPECT_GT(attached.max_relative_error, 1e-2) << attached.report();
}

TEST(BidirectionalLoss, PartsMatchDirectComputation) {
  for (MmdEstimator est : {MmdEstimator::kBiased, MmdEstimator::kUnbiased}) {
    const Problem prob(5);
    const BidirectionalLossOptions o = only(4, 250, 350, 1.5, est);
    const double scale = 0.3;
    BidirectionalWorkspace<double> ws;
    const BidirectionalParts parts = bidirectional_loss<double>(prob.inn, prob.theta, prob.pose,
                                                                prob.noise, o, scale, ws, nullptr);
    BidirectionalParts with_grad;
    prob.analytic(o, scale, &with_grad);

    const Eigen::Index B = prob.theta.rows();
    Inn<double>::Workspace iw;
    const double ly = (prob.base_out.leftCols(prob.m) - prob.pose).rowwise().squaredNorm().mean();
    const double lz = mmd2(prob.base_out, prob.target, kLatentMmdWidths, est);
    RowMat<double> gen(B, prob.n), in(B, prob.n), rec(B, prob.n);
    prob.inn.inverse(prob.target, gen, iw);
    const double lx = mmd2(gen, prob.theta, kBackwardMmdWidths, est);
    in << prob.pose, prob.base_out.rightCols(prob.d);
    prob.inn.inverse(in, rec, iw);
    const double lrec = (rec - prob.theta).rowwise().squaredNorm().mean();

    EXPECT_NEAR(parts.forward, ly, 1e-13);
    EXPECT_NEAR(parts.latent, lz, 1e-13);
    EXPECT_NEAR(mmd2_exact(prob.base_out, prob.target, kLatentMmdWidths, est), lz, 1e-13);
    EXPECT_NEAR(mmd2_exact(gen, prob.theta, kBackwardMmdWidths, est), lx, 1e-13);
    EXPECT_NEAR(parts.backward, lx, 1e-13);
    EXPECT_NEAR(parts.reconstruction, lrec, 1e-13);
    EXPECT_NEAR(parts.total, 4 * ly + scale * (250 * lz + 350 * lx) + 1.5 * lrec, 1e-11);
    EXPECT_GT(parts.latent, 0.0);
    EXPECT_GT(parts.backward, 0.0);
    EXPECT_GT(parts.reconstruction, 0.0);
    for (double BidirectionalParts::*f :
         {&BidirectionalParts::total, &BidirectionalParts::forward, &BidirectionalParts::latent,
          &BidirectionalParts::backward, &BidirectionalParts::reconstruction}) {
      EXPECT_DOUBLE_EQ(parts.*f, with_grad.*f);
    }
  }
}

TEST(BidirectionalLoss, ZeroWeightTermsAreSkippedAndGradientAccumulates) {
  const Problem prob(4);
  BidirectionalLossOptions o = only(5, 0, 0, 0, MmdEstimator::kBiased);
  BidirectionalWorkspace<double> ws;
  const BidirectionalParts parts =
      bidirectional_loss<double>(prob.inn, prob.theta, prob.pose, prob.noise, o, 1.0, ws, nullptr);
  EXPECT_EQ(parts.latent, 0.0);
  EXPECT_EQ(parts.backward, 0.0);
  EXPECT_EQ(parts.reconstruction, 0.0);
  EXPECT_DOUBLE_EQ(parts.total, 5 * parts.forward);

  // grad accumulates: two calls give twice one call's gradient.
  o = only(5, 300, 300, 1, MmdEstimator::kBiased);
  const Eigen::VectorXd once = prob.analytic(o, 1.0);
  Eigen::VectorXd twice = Eigen::VectorXd::Zero(prob.inn.num_params());
  for (int k = 0; k < 2; ++k) {
    bidirectional_loss<double>(prob.inn, prob.theta, prob.pose, prob.noise, o, 1.0, ws,
                               twice.data());
  }
  EXPECT_LT((twice - 2 * once).norm(), 1e-12 * once.norm());

  // mmd_scale 0 removes the MMD terms from total and gradient, not from the
  // reported parts.
  const Eigen::VectorXd fit_only = prob.analytic(only(5, 0, 0, 1, MmdEstimator::kBiased), 1.0);
  BidirectionalParts scaled0;
  const Eigen::VectorXd unramped = prob.analytic(o, 0.0, &scaled0);
  EXPECT_LT((unramped - fit_only).norm(), 1e-12 * fit_only.norm());
  EXPECT_GT(scaled0.latent, 0.0);
  EXPECT_DOUBLE_EQ(scaled0.total, 5 * scaled0.forward + scaled0.reconstruction);
}

TEST(BidirectionalLoss, InvalidOptionsAndArgumentsThrowNamingTheField) {
  const Problem prob(4);
  BidirectionalWorkspace<double> ws;
  auto message = [&](const BidirectionalLossOptions& o, double scale, const RowMat<double>& theta,
                     const RowMat<double>& pose, const RowMat<double>& noise) -> std::string {
    try {
      bidirectional_loss<double>(prob.inn, theta, pose, noise, o, scale, ws, nullptr);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    std::function<void(BidirectionalLossOptions&)> edit;
    const char* field;
  };
  const std::vector<Case> cases = {
      {[](BidirectionalLossOptions& o) { o.w_forward = -1; }, "w_forward"},
      {[&](BidirectionalLossOptions& o) { o.w_latent = nan; }, "w_latent"},
      {[&](BidirectionalLossOptions& o) { o.w_backward = inf; }, "w_backward"},
      {[](BidirectionalLossOptions& o) { o.w_reconstruction = -0.5; }, "w_reconstruction"},
      {[](BidirectionalLossOptions& o) { o.latent_widths.clear(); }, "latent_widths"},
      {[](BidirectionalLossOptions& o) {
         o.backward_widths = {0.05, 0.0};
       },
       "backward_widths"},
      {[&](BidirectionalLossOptions& o) { o.latent_widths = {nan}; }, "latent_widths"},
  };
  for (const Case& c : cases) {
    BidirectionalLossOptions o;
    c.edit(o);
    std::string why;
    EXPECT_FALSE(o.is_valid(&why)) << c.field;
    EXPECT_THAT(why, HasSubstr(c.field));
    EXPECT_THAT(message(o, 1.0, prob.theta, prob.pose, prob.noise), HasSubstr(c.field));
  }
  std::string why;
  EXPECT_TRUE(BidirectionalLossOptions{}.is_valid(&why)) << why;

  const BidirectionalLossOptions ok;
  EXPECT_THAT(message(ok, -0.1, prob.theta, prob.pose, prob.noise), HasSubstr("mmd_scale"));
  EXPECT_THAT(message(ok, nan, prob.theta, prob.pose, prob.noise), HasSubstr("mmd_scale"));
  EXPECT_THAT(message(ok, 1.0, prob.theta, prob.pose, prob.noise.leftCols(1)), HasSubstr("noise"));
  EXPECT_THAT(message(ok, 1.0, prob.theta, prob.pose, prob.noise.topRows(5)), HasSubstr("noise"));
  EXPECT_THAT(message(ok, 1.0, prob.theta.leftCols(3), prob.pose, prob.noise), HasSubstr("theta"));
  EXPECT_THAT(message(ok, 1.0, prob.theta, prob.pose.topRows(5), prob.noise), HasSubstr("pose"));
  BidirectionalLossOptions unbiased;
  unbiased.estimator = MmdEstimator::kUnbiased;
  EXPECT_THAT(
      message(unbiased, 1.0, prob.theta.topRows(1), prob.pose.topRows(1), prob.noise.topRows(1)),
      HasSubstr("theta"));
}

TEST(MmdRamp, StartsNearZeroRisesMonotonicallyAndReachesOne) {
  const std::int64_t ramp = 1000;
  EXPECT_NEAR(mmd_ramp(0, ramp), 0.004, 1e-15);
  double prev = 0;
  for (std::int64_t t = 0; t <= 1500; ++t) {
    const double r = mmd_ramp(t, ramp);
    EXPECT_GT(r, prev) << t;  // strictly rising until 1, then 1
    if (t >= ramp) {
      EXPECT_EQ(r, 1.0) << t;
      prev = 0.999;  // stays at 1 from here on
    } else {
      EXPECT_LT(r, 1.0) << t;
      prev = r;
    }
  }
  // The authors' curve min(1, 2·0.002^(1 − t/T)) with T = R / (1 − ln 2/ln 500).
  const double T = double(ramp) / (1 - std::log(2.0) / std::log(500.0));
  for (std::int64_t t : {0, 100, 400, 777, 999, 1000, 1200}) {
    EXPECT_NEAR(mmd_ramp(t, ramp), std::min(1.0, 2 * std::pow(0.002, 1 - t / T)), 1e-12) << t;
  }
  EXPECT_EQ(mmd_ramp(0, 0), 1.0);
  EXPECT_EQ(mmd_ramp(12, 0), 1.0);
  EXPECT_THROW(mmd_ramp(-1, 10), std::invalid_argument);
  EXPECT_THROW(mmd_ramp(0, -10), std::invalid_argument);
}

// A tiny bidirectional training run (default weights, no ramp, plain Adam):
// both distribution-matching terms fall. The INN starts as the identity, so
// at first g_z(θ) = θ_3,4 ~ N(0, 0.25 I) against N(0, I) in L_z, and
// g⁻¹([x, ζ]) = [x, ζ] against θ in L_x.
TEST(BidirectionalLoss, TrainingLowersBothMmdTerms) {
  // One thread: at this size Eigen's OpenMP GEMM spends its time waiting.
  const int saved_threads = Eigen::nbThreads();
  Eigen::setNbThreads(1);
  const PlanarChain arm = paper_arm(4);
  DatasetOptions data_options;
  data_options.samples = 20000;
  data_options.validation = 1;
  data_options.test = 1;
  data_options.seed = 17;
  data_options.threads = 1;
  const DataSplits data = generate_dataset(arm, JointPrior::paper(4), data_options);
  const RowMat<float> all_theta = data.train.theta.cast<float>();
  const RowMat<float> all_pose = data.train.pose.cast<float>();
  const Eigen::Index N = all_theta.rows();

  InnConfig config;
  config.dim = 4;
  config.blocks = 2;
  config.hidden = 32;
  config.seed = 9;
  Inn<float> inn(config);
  Adam adam(inn.num_params(), AdamOptions{});
  const BidirectionalLossOptions options;  // the defaults: 5, 300, 300
  BidirectionalWorkspace<float> ws;
  const Eigen::Index B = 200;
  const int steps = 300, window = 20;
  RowMat<float> theta(B, 4), pose(B, 2), noise(B, 2);
  Vec<float> grad(inn.num_params());
  Rng rng(23);
  std::vector<double> latent, backward;
  for (int step = 0; step < steps; ++step) {
    for (Eigen::Index i = 0; i < B; ++i) {
      const auto row = static_cast<Eigen::Index>(rng.uniform_int(N));
      theta.row(i) = all_theta.row(row);
      pose.row(i) = all_pose.row(row);
      for (int j = 0; j < 2; ++j) noise(i, j) = static_cast<float>(rng.normal());
    }
    grad.setZero();
    const BidirectionalParts parts =
        bidirectional_loss<float>(inn, theta, pose, noise, options, 1.0, ws, grad.data());
    ASSERT_TRUE(std::isfinite(parts.total)) << step;
    latent.push_back(parts.latent);
    backward.push_back(parts.backward);
    adam.step(inn.params().data(), grad.data(), 1e-3);
  }
  auto mean = [&](const std::vector<double>& v, int from) {
    double s = 0;
    for (int k = from; k < from + window; ++k) s += v[k];
    return s / window;
  };
  const double lz0 = mean(latent, 0), lz1 = mean(latent, steps - window);
  const double lx0 = mean(backward, 0), lx1 = mean(backward, steps - window);
  RecordProperty("latent_first", std::to_string(lz0));
  RecordProperty("latent_last", std::to_string(lz1));
  RecordProperty("backward_first", std::to_string(lx0));
  RecordProperty("backward_last", std::to_string(lx1));
  std::printf("L_z %.5f -> %.5f, L_x %.5f -> %.5f\n", lz0, lz1, lx0, lx1);
  Eigen::setNbThreads(saved_threads);
  // Measured (this seed, 300 steps, lr 1e-3): L_z 0.847 -> 0.034 (×0.040),
  // L_x 0.480 -> 0.038 (×0.079), means over the first and last 20 steps.
  EXPECT_LT(lz1, 0.15 * lz0);
  EXPECT_LT(lx1, 0.25 * lx0);
}

}  // namespace
}  // namespace innik
