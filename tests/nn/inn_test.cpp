#include "innik/nn/inn.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include "gradient_checker.hpp"

namespace innik {
namespace {

using innik::testing::check_gradient;

template <typename T>
RowMat<T> random_matrix(Rng& rng, int rows, int cols, double scale = 1.0) {
  RowMat<T> m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = T(scale * rng.normal());
  return m;
}

// An INN whose weights are all random (no identity blocks), so the tests
// see real couplings and real clamps.
template <typename T>
Inn<T> random_inn(int dim, int blocks, int hidden, double scale = 0.1, std::uint64_t seed = 5) {
  InnConfig c;
  c.dim = dim;
  c.blocks = blocks;
  c.hidden = hidden;
  c.seed = seed;
  Inn<T> inn(c);
  Rng rng(seed + 100);
  for (auto& p : inn.params()) p = T(scale * rng.normal());
  return inn;
}

template <typename T>
double max_rel(const RowMat<T>& a, const RowMat<T>& b) {
  return double((a - b).cwiseAbs().maxCoeff() / std::max(T(1), b.cwiseAbs().maxCoeff()));
}

TEST(Inn, ParameterCountMatchesPaperSize) {
  InnConfig c;  // 6 blocks, 2×512 hidden
  c.dim = 4;
  const Inn<float> inn(c);
  // Two subnets per block: 2 → 512 → 512 → 4 each.
  EXPECT_EQ(inn.num_params(), 6 * 2 * (2 * 512 + 512 + 512 * 512 + 512 + 512 * 4 + 4));
  EXPECT_EQ(inn.permutations().size(), 5u);
}

TEST(Inn, StartsAsIdentityUpToPermutation) {
  InnConfig c;
  c.dim = 5;
  c.blocks = 3;
  c.hidden = 16;
  const Inn<double> inn(c);
  Rng rng(1);
  const RowMat<double> x = random_matrix<double>(rng, 7, 5);
  RowMat<double> y(7, 5);
  Inn<double>::Workspace ws;
  Eigen::VectorXd ld(7);
  inn.forward(x, y, ws, ld.data());
  // The composition of the permutations maps columns around but keeps values.
  RowMat<double> expect = x;
  for (const auto& perm : inn.permutations()) {
    RowMat<double> next(7, 5);
    for (int i = 0; i < 5; ++i) next.col(i) = expect.col(perm[i]);
    expect = next;
  }
  EXPECT_EQ(y, expect);
  EXPECT_EQ(ld.cwiseAbs().maxCoeff(), 0.0);
}

TEST(Inn, PermutationsArePermutationsAndSeeded) {
  InnConfig c;
  c.dim = 6;
  c.seed = 3;
  const Inn<float> a(c), b(c);
  EXPECT_EQ(a.permutations(), b.permutations());
  c.seed = 4;
  const Inn<float> other(c);
  EXPECT_NE(a.permutations(), other.permutations());
  for (const auto& p : a.permutations()) {
    std::vector<int> sorted = p;
    std::sort(sorted.begin(), sorted.end());
    for (int i = 0; i < 6; ++i) EXPECT_EQ(sorted[i], i);
  }
  Inn<float> bad(c);
  EXPECT_THROW(bad.set_permutations({{0, 0, 1, 2, 3, 4}}), std::invalid_argument);
}

template <typename T>
void check_round_trips(double tol) {
  for (int dim : {4, 5, 6}) {
    const Inn<T> inn = random_inn<T>(dim, 4, 32);
    Rng rng(dim);
    const RowMat<T> u = random_matrix<T>(rng, 64, dim);
    RowMat<T> v(64, dim), u2(64, dim), v2(64, dim);
    typename Inn<T>::Workspace ws;
    inn.forward(u, v, ws);
    inn.inverse(v, u2, ws);
    EXPECT_LT(max_rel(u2, u), tol) << "inverse(forward(u)), dim " << dim;
    // The map must do something, or the test proves nothing.
    EXPECT_GT(max_rel(v, u), 0.05);
    inn.inverse(u, v2, ws);
    inn.forward(v2, u2, ws);
    EXPECT_LT(max_rel(u2, u), tol) << "forward(inverse(v)), dim " << dim;
  }
}

TEST(Inn, InverseUndoesForwardFloat) { check_round_trips<float>(1e-5); }
TEST(Inn, InverseUndoesForwardDouble) { check_round_trips<double>(1e-12); }

TEST(Inn, LogDetMatchesFiniteDifferenceJacobian) {
  for (int dim : {4, 5, 6}) {
    const Inn<double> inn = random_inn<double>(dim, 4, 16, 0.15);
    Rng rng(dim + 10);
    const RowMat<double> u = random_matrix<double>(rng, 1, dim);
    Inn<double>::Workspace ws;
    RowMat<double> v(1, dim), vp(1, dim), vm(1, dim);
    double ld;
    inn.forward(u, v, ws, &ld);
    Eigen::MatrixXd J(dim, dim);
    const double h = 1e-6;
    for (int j = 0; j < dim; ++j) {
      RowMat<double> up = u, um = u;
      up(0, j) += h;
      um(0, j) -= h;
      inn.forward(up, vp, ws);
      inn.forward(um, vm, ws);
      J.col(j) = ((vp - vm) / (2 * h)).transpose();
    }
    EXPECT_NEAR(ld, std::log(std::abs(J.determinant())), 1e-7) << "dim " << dim;
    EXPECT_GT(std::abs(ld), 0.01);  // a real, non-volume-preserving map
  }
}

// L = Σ W ⊙ g(u) + w·Σ log_det (forward) or Σ W ⊙ g⁻¹(v) (inverse).
struct Objective {
  const Inn<double>* base;
  RowMat<double> input, upstream;
  Eigen::VectorXd ld_weight;
  bool inverse;
  double operator()(const Eigen::VectorXd& params, const RowMat<double>& in) const {
    Inn<double> inn = *base;
    inn.params() = params;
    Inn<double>::Workspace ws;
    RowMat<double> out(in.rows(), in.cols());
    Eigen::VectorXd ld(in.rows());
    if (inverse) {
      inn.inverse(in, out, ws);
      return (out.array() * upstream.array()).sum();
    }
    inn.forward(in, out, ws, ld.data());
    return (out.array() * upstream.array()).sum() + ld.dot(ld_weight);
  }
};

void check_inn_gradients(bool inverse) {
  for (int dim : {4, 5}) {
    const Inn<double> inn = random_inn<double>(dim, 3, 8, 0.2, 11);
    Rng rng(40 + dim);
    Objective obj{&inn, random_matrix<double>(rng, 3, dim), random_matrix<double>(rng, 3, dim),
                  Eigen::VectorXd(3), inverse};
    for (int i = 0; i < 3; ++i) obj.ld_weight[i] = rng.normal();
    Inn<double>::Workspace ws;
    RowMat<double> out(3, dim), d_in(3, dim);
    Eigen::VectorXd ld(3);
    Vec<double> grad = Vec<double>::Zero(inn.num_params());
    RowMatRef<double> d_in_ref(d_in);
    if (inverse) {
      inn.inverse(obj.input, out, ws);
      inn.backward_inverse(obj.upstream, ws, grad.data(), &d_in_ref);
    } else {
      inn.forward(obj.input, out, ws, ld.data());
      inn.backward_forward(obj.upstream, obj.ld_weight.data(), ws, grad.data(), &d_in_ref);
    }
    const auto pc = check_gradient([&](const Eigen::VectorXd& p) { return obj(p, obj.input); },
                                   inn.params(), grad, 1e-4, 1e-4, 2000);
    EXPECT_LT(pc.max_relative_error, 1e-6)
        << (inverse ? "inverse" : "forward") << " params, dim " << dim << ": " << pc.report();
    const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(obj.input.data(), obj.input.size());
    const Eigen::VectorXd dx = Eigen::Map<const Eigen::VectorXd>(d_in.data(), d_in.size());
    const auto ic = check_gradient(
        [&](const Eigen::VectorXd& xf) {
          return obj(inn.params(), Eigen::Map<const RowMat<double>>(xf.data(), 3, dim));
        },
        x, dx);
    EXPECT_LT(ic.max_relative_error, 1e-6)
        << (inverse ? "inverse" : "forward") << " input, dim " << dim << ": " << ic.report();
  }
}

TEST(Inn, ForwardGradientsIncludingLogDet) { check_inn_gradients(false); }
TEST(Inn, InverseGradients) { check_inn_gradients(true); }

TEST(Inn, GradientsAccumulate) {
  const Inn<double> inn = random_inn<double>(4, 2, 8);
  Rng rng(2);
  const RowMat<double> u = random_matrix<double>(rng, 5, 4), up = random_matrix<double>(rng, 5, 4);
  Inn<double>::Workspace ws;
  RowMat<double> v(5, 4);
  Vec<double> once = Vec<double>::Zero(inn.num_params()), twice = once;
  inn.forward(u, v, ws);
  inn.backward_forward(up, nullptr, ws, once.data(), nullptr);
  inn.backward_forward(up, nullptr, ws, twice.data(), nullptr);
  inn.backward_forward(up, nullptr, ws, twice.data(), nullptr);
  EXPECT_LT((twice - 2 * once).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Inn, RejectsBadConfigAndSizes) {
  InnConfig c;
  c.dim = 1;
  EXPECT_THROW(Inn<float>{c}, std::invalid_argument);
  c.dim = 4;
  c.blocks = 0;
  EXPECT_THROW(Inn<float>{c}, std::invalid_argument);
  c.blocks = 2;
  c.clamp = 0;
  EXPECT_THROW(Inn<float>{c}, std::invalid_argument);
  c.clamp = 2;
  const Inn<float> inn(c);
  Inn<float>::Workspace ws;
  RowMat<float> in(3, 5), out(3, 5);
  EXPECT_THROW(inn.forward(in, out, ws), std::invalid_argument);
  RowMat<float> good(3, 4), short_out(2, 4);
  good.setZero();
  EXPECT_THROW(inn.forward(good, short_out, ws), std::invalid_argument);
  EXPECT_THROW(inn.inverse(good, short_out, ws), std::invalid_argument);
}

}  // namespace
}  // namespace innik
