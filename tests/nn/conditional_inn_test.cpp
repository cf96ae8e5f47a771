#include "innik/nn/conditional_inn.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include "expect_invalid.hpp"
#include "gradient_checker.hpp"
#include "innik/nn/conditional_sampling.hpp"
#include "innik/robot/kinematics.hpp"
#include "innik/core/thread_pool.hpp"
#include "innik/train/conditional_loss.hpp"

namespace innik {
namespace {

using innik::testing::check_gradient;

RowMat<double> random_matrix(Rng& rng, int rows, int cols, double scale = 1.0) {
  RowMat<double> m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = scale * rng.normal();
  return m;
}

// Random weights everywhere (no identity blocks), so couplings, the
// conditions' paths and the clamps are all exercised.
template <typename T>
ConditionalInn<T> random_net(int dim, int cond, int blocks, double scale = 0.3) {
  ConditionalInnConfig c;
  c.dof = dim;
  c.dim = dim;
  c.cond_dim = cond;
  c.blocks = blocks;
  c.hidden = 8;
  c.seed = 3;
  ConditionalInn<T> net(c);
  Rng rng(17);
  for (auto& p : net.params()) p = T(scale * rng.normal());
  return net;
}

TEST(ConditionalInn, WidthIsEvenAndAtLeastFour) {
  EXPECT_EQ(conditional_width(2), 4);
  EXPECT_EQ(conditional_width(4), 4);
  EXPECT_EQ(conditional_width(5), 6);
  EXPECT_EQ(conditional_width(7), 8);
}

TEST(ConditionalInn, InvalidConfigNamesTheField) {
  ConditionalInnConfig c;
  c.dim = 3;
  c.dof = 4;
  innik::testing::expect_invalid([&] { ConditionalInn<float> n(c); }, "dim");
  c = ConditionalInnConfig{};
  c.softflow = true;
  c.cond_dim = 1;
  innik::testing::expect_invalid([&] { ConditionalInn<float> n(c); }, "cond_dim");
}

TEST(ConditionalInn, InverseUndoesForwardAndDependsOnTheCondition) {
  for (int dim : {4, 5, 6}) {
    const auto net = random_net<double>(dim, 3, 4);
    Rng rng(dim);
    const RowMat<double> theta = random_matrix(rng, 9, dim);
    const RowMat<double> cond = random_matrix(rng, 9, 3);
    RowMat<double> z(9, dim), back(9, dim), z_other(9, dim);
    ConditionalInn<double>::Workspace ws;
    net.forward(theta, cond, z, ws);
    net.inverse(z, cond, back, ws);
    EXPECT_LT((back - theta).cwiseAbs().maxCoeff(), 1e-12) << "dim " << dim;
    const RowMat<double> cond2 = random_matrix(rng, 9, 3);
    net.forward(theta, cond2, z_other, ws);
    EXPECT_GT((z_other - z).cwiseAbs().maxCoeff(), 1e-3) << "the condition has no effect";
  }
}

TEST(ConditionalInn, LogDetMatchesFiniteDifferenceJacobian) {
  const auto net = random_net<double>(4, 2, 3);
  Rng rng(2);
  const RowMat<double> theta = random_matrix(rng, 1, 4), cond = random_matrix(rng, 1, 2);
  RowMat<double> z(1, 4);
  ConditionalInn<double>::Workspace ws;
  double ld = 0;
  net.forward(theta, cond, z, ws, &ld);
  Eigen::MatrixXd J(4, 4);
  const double h = 1e-6;
  for (int j = 0; j < 4; ++j) {
    RowMat<double> up = theta, down = theta, zu(1, 4), zd(1, 4);
    up(0, j) += h;
    down(0, j) -= h;
    net.forward(up, cond, zu, ws);
    net.forward(down, cond, zd, ws);
    J.col(j) = ((zu - zd) / (2 * h)).transpose();
  }
  EXPECT_NEAR(ld, std::log(std::abs(J.determinant())), 1e-7);
}

// L = Σ w ⊙ out (+ Σ v ⊙ log_det forward): gradients w.r.t. params, input
// and condition against central differences, in both directions.
void check_gradients(bool inverse) {
  const int dim = 6, cc = 3, B = 4;
  auto net = random_net<double>(dim, cc, 3);
  Rng rng(inverse ? 8 : 9);
  const RowMat<double> in = random_matrix(rng, B, dim), cond = random_matrix(rng, B, cc);
  const RowMat<double> w = random_matrix(rng, B, dim);
  const Eigen::VectorXd v = Eigen::VectorXd::Random(B);
  ConditionalInn<double>::Workspace ws;
  auto value = [&](const RowMat<double>& x, const RowMat<double>& c) {
    RowMat<double> out(B, dim);
    Eigen::VectorXd ld(B);
    if (inverse) {
      net.inverse(x, c, out, ws);
      return out.cwiseProduct(w).sum();
    }
    net.forward(x, c, out, ws, ld.data());
    return out.cwiseProduct(w).sum() + ld.dot(v);
  };
  value(in, cond);
  Eigen::VectorXd grad = Eigen::VectorXd::Zero(net.num_params());
  RowMat<double> d_in(B, dim), d_cond(B, cc);
  RowMatRef<double> d_in_ref(d_in), d_cond_ref(d_cond);
  if (inverse) {
    net.backward_inverse(w, ws, grad.data(), &d_in_ref, &d_cond_ref);
  } else {
    net.backward_forward(w, v.data(), ws, grad.data(), &d_in_ref, &d_cond_ref);
  }
  const Vec<double> p0 = net.params();
  const auto pc = check_gradient(
      [&](const Eigen::VectorXd& p) {
        net.params() = p;
        const double f = value(in, cond);
        net.params() = p0;
        return f;
      },
      p0, grad);
  EXPECT_LT(pc.max_relative_error, 1e-6) << "params: " << pc.report();
  const Eigen::Map<const Eigen::VectorXd> in_flat(in.data(), in.size());
  const auto ic = check_gradient(
      [&](const Eigen::VectorXd& x) {
        return value(Eigen::Map<const RowMat<double>>(x.data(), B, dim), cond);
      },
      in_flat, Eigen::Map<const Eigen::VectorXd>(d_in.data(), d_in.size()));
  EXPECT_LT(ic.max_relative_error, 1e-6) << "input: " << ic.report();
  const Eigen::Map<const Eigen::VectorXd> cond_flat(cond.data(), cond.size());
  const auto cg = check_gradient(
      [&](const Eigen::VectorXd& c) {
        return value(in, Eigen::Map<const RowMat<double>>(c.data(), B, cc));
      },
      cond_flat, Eigen::Map<const Eigen::VectorXd>(d_cond.data(), d_cond.size()));
  EXPECT_LT(cg.max_relative_error, 1e-6) << "condition: " << cg.report();
}

TEST(ConditionalInn, ForwardGradientsIncludingLogDet) { check_gradients(false); }
TEST(ConditionalInn, InverseGradients) { check_gradients(true); }

TEST(ConditionalInn, NllGradientMatchesCentralDifferences) {
  auto net = random_net<double>(4, 2, 3);
  Rng rng(4);
  const RowMat<double> theta = random_matrix(rng, 5, 4), cond = random_matrix(rng, 5, 2);
  ConditionalLossWorkspace<double> ws;
  Eigen::VectorXd grad = Eigen::VectorXd::Zero(net.num_params());
  const ConditionalLossParts parts = conditional_nll<double>(net, theta, cond, ws, grad.data());
  EXPECT_NEAR(parts.total, parts.latent - parts.log_det, 1e-12);
  const Vec<double> p0 = net.params();
  const auto r = check_gradient(
      [&](const Eigen::VectorXd& p) {
        net.params() = p;
        const double f = conditional_nll<double>(net, theta, cond, ws, nullptr).total;
        net.params() = p0;
        return f;
      },
      p0, grad);
  EXPECT_LT(r.max_relative_error, 1e-6) << r.report();
}

// A batch of 300 is cut into 4 chunks (conditional_chunks): the NLL and its
// gradient are the mean of the rows' own, to rounding, and the same bit for
// bit on a pool of 2 or 3 threads as on the calling thread alone.
TEST(ConditionalInn, ChunkedNllIsTheRowMeanOnAnyThreadCount) {
  EXPECT_EQ(conditional_chunks(127), 1);
  EXPECT_EQ(conditional_chunks(128), 2);
  EXPECT_EQ(conditional_chunks(500), 4);
  EXPECT_EQ(conditional_chunks(1 << 20), 16);
  const auto net = random_net<double>(4, 2, 3);
  Rng rng(5);
  const int B = 300;
  const RowMat<double> theta = random_matrix(rng, B, 4), cond = random_matrix(rng, B, 2);
  ConditionalLossWorkspace<double> ws;
  Vec<double> grad = Vec<double>::Zero(net.num_params());
  const ConditionalLossParts parts = conditional_nll<double>(net, theta, cond, ws, grad.data());
  double mean_nll = 0;
  Vec<double> mean_grad = Vec<double>::Zero(net.num_params());
  for (int r = 0; r < B; ++r) {
    Vec<double> g = Vec<double>::Zero(net.num_params());
    mean_nll += conditional_nll<double>(net, theta.middleRows(r, 1), cond.middleRows(r, 1), ws,
                                        g.data())
                    .total /
                B;
    mean_grad += g / B;
  }
  EXPECT_NEAR(parts.total, mean_nll, 1e-12 * std::abs(mean_nll));
  EXPECT_LT((grad - mean_grad).norm(), 1e-12 * mean_grad.norm());
  for (int threads : {2, 3}) {
    ThreadPool pool(threads);
    ConditionalLossWorkspace<double> pooled;
    pooled.pool = &pool;
    Vec<double> g = Vec<double>::Zero(net.num_params());
    EXPECT_EQ(conditional_nll<double>(net, theta, cond, pooled, g.data()).total, parts.total);
    EXPECT_EQ(g, grad) << threads << " threads";
  }
}

TEST(ConditionalInn, NllOfIdentityIsHalfSquaredNorm) {
  ConditionalInnConfig c;  // fresh: every block the identity
  c.hidden = 4;
  const ConditionalInn<double> net(c);
  RowMat<double> theta(2, 4), cond = RowMat<double>::Zero(2, 2);
  theta << 1, 0, 0, 0, 0, 2, 0, 0;
  ConditionalLossWorkspace<double> ws;
  const auto parts = conditional_nll<double>(net, theta, cond, ws, nullptr);
  EXPECT_NEAR(parts.log_det, 0.0, 1e-15);
  EXPECT_NEAR(parts.total, (0.5 * 1 + 0.5 * 4) / 2, 1e-15);
}

TEST(ConditionalInn, SamplesFollowTemperatureAndNormalisation) {
  const PlanarChain robot = paper_arm(4);
  ConditionalInnConfig c;  // identity blocks: θ = z
  c.hidden = 4;
  ConditionalInn<float> net(c);
  net.set_normalization(Eigen::Vector2d(1, 0), Eigen::Vector2d(2, 2));
  RowMat<float> cond;
  const Eigen::Vector2d pose(3, 2);
  fill_conditions(net, robot, pose.data(), 1, 0.0f, cond);
  EXPECT_FLOAT_EQ(cond(0, 0), 1.0f);
  EXPECT_FLOAT_EQ(cond(0, 1), 1.0f);
  ConditionalSampleWorkspace ws;
  Rng rng(1);
  sample_conditional(net, robot, pose.data(), 4000, 0.25, rng, ws);
  const double sd = std::sqrt(ws.theta.cast<double>().array().square().mean());
  EXPECT_NEAR(sd, 0.25, 0.01);
  innik::testing::expect_invalid(
      [&] { sample_conditional(net, robot, pose.data(), 1, 0.0, rng, ws); }, "temperature");
}

}  // namespace
}  // namespace innik
