#include "innik/nn/nn.hpp"

#include <gtest/gtest.h>

#include "gradient_checker.hpp"

namespace innik {
namespace {

using innik::testing::check_gradient;

RowMat<double> random_matrix(Rng& rng, int rows, int cols) {
  RowMat<double> m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = rng.normal();
  return m;
}

// L = Σ upstream ⊙ net(x): dL/d out = upstream.
struct MlpProblem {
  Mlp net;
  Vec<double> params;
  RowMat<double> x, upstream;
  MlpProblem(int in, int hidden, int layers, int out, int batch) {
    Eigen::Index offset = 0;
    net = Mlp(in, hidden, layers, out, &offset);
    Rng rng(17);
    params.resize(offset);
    for (auto& p : params) p = 0.5 * rng.normal();  // non-zero last layer too
    x = random_matrix(rng, batch, in);
    upstream = random_matrix(rng, batch, out);
  }
  double loss(const Vec<double>& p, const RowMat<double>& input) const {
    MlpCache<double> cache;
    net.resize(cache, input.rows());
    RowMat<double> out(input.rows(), net.out());
    net.forward<double>(p.data(), input, cache, out);
    return (out.array() * upstream.array()).sum();
  }
};

TEST(Mlp, LayoutCountsParameters) {
  Eigen::Index offset = 10;
  const Mlp net(2, 512, 2, 4, &offset);
  // 2·512+512 + 512·512+512 + 512·4+4
  EXPECT_EQ(offset - 10, 1536 + 262656 + 2052);
  EXPECT_EQ(net.layers().size(), 3u);
  EXPECT_EQ(net.layers().front().w_offset, 10);
}

TEST(Mlp, ForwardMatchesHandComputation) {
  Eigen::Index offset = 0;
  const Mlp net(1, 2, 1, 1, &offset);
  // W1 = [1, -1], b1 = [0, 0.5], W2 = [2; 3], b2 = [0.25]
  Vec<double> p(offset);
  p << 1, -1, 0, 0.5, 2, 3, 0.25;
  MlpCache<double> cache;
  net.resize(cache, 2);
  RowMat<double> x(2, 1), out(2, 1);
  x << 1.0, -2.0;
  net.forward<double>(p.data(), x, cache, out);
  // x=1: h = relu([1, -0.5]) = [1, 0] → 2 + 0.25
  // x=-2: h = relu([-2, 2.5]) = [0, 2.5] → 7.5 + 0.25
  EXPECT_DOUBLE_EQ(out(0, 0), 2.25);
  EXPECT_DOUBLE_EQ(out(1, 0), 7.75);
}

TEST(Mlp, GradientsMatchCentralDifferences) {
  for (int layers : {0, 1, 2}) {
    const MlpProblem prob(3, 8, layers, 5, 4);
    MlpCache<double> cache;
    prob.net.resize(cache, prob.x.rows());
    RowMat<double> out(prob.x.rows(), 5), d_x(prob.x.rows(), 3);
    prob.net.forward<double>(prob.params.data(), prob.x, cache, out);
    Vec<double> grad = Vec<double>::Zero(prob.params.size());
    RowMatRef<double> d_x_ref(d_x);
    prob.net.backward<double>(prob.params.data(), prob.x, cache, prob.upstream, grad.data(),
                              &d_x_ref);
    const auto params_check = check_gradient(
        [&](const Eigen::VectorXd& p) { return prob.loss(p, prob.x); }, prob.params, grad);
    EXPECT_LT(params_check.max_relative_error, 1e-6)
        << "layers " << layers << ": " << params_check.report();
    const Eigen::VectorXd x_flat = Eigen::Map<const Eigen::VectorXd>(prob.x.data(), prob.x.size());
    const Eigen::VectorXd dx_flat = Eigen::Map<const Eigen::VectorXd>(d_x.data(), d_x.size());
    const auto input_check = check_gradient(
        [&](const Eigen::VectorXd& xf) {
          const RowMat<double> xm = Eigen::Map<const RowMat<double>>(xf.data(), prob.x.rows(), 3);
          return prob.loss(prob.params, xm);
        },
        x_flat, dx_flat);
    EXPECT_LT(input_check.max_relative_error, 1e-6)
        << "layers " << layers << ": " << input_check.report();
  }
}

TEST(Mlp, ZeroInitialisedLastLayer) {
  Eigen::Index offset = 0;
  const Mlp net(3, 16, 2, 4, &offset);
  Vec<float> p(offset);
  Rng rng(1);
  net.initialize(rng, p.data());
  const DenseLayout& last = net.layers().back();
  for (Eigen::Index i = last.w_offset; i < offset; ++i) EXPECT_EQ(p[i], 0.0f);
  const DenseLayout& first = net.layers().front();
  EXPECT_GT(p.segment(first.w_offset, 48).cwiseAbs().maxCoeff(), 0.1f);
  EXPECT_LE(p.segment(first.w_offset, 48).cwiseAbs().maxCoeff(), 1 / std::sqrt(3.0f));
}

}  // namespace
}  // namespace innik
