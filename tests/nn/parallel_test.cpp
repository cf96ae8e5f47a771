// Data-parallel INN passes (a ThreadPool on the workspace): the same
// outputs, log-dets and gradients as one thread up to float rounding,
// bit-identical from run to run for a given thread count (the pool itself:
// tests/core/thread_pool_test.cpp).
#include <gtest/gtest.h>

#include "innik/core/random.hpp"
#include "innik/core/thread_pool.hpp"
#include "innik/nn/inn.hpp"

namespace innik {
namespace {

RowMat<float> random_matrix(Rng& rng, Eigen::Index rows, int cols, double scale) {
  RowMat<float> m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = float(scale * rng.normal());
  return m;
}

Inn<float> random_inn() {
  InnConfig c;
  c.dim = 5;  // uneven halves
  c.blocks = 3;
  c.hidden = 48;
  c.seed = 4;
  Inn<float> inn(c);
  Rng rng(8);
  for (auto& p : inn.params()) p = float(0.1 * rng.normal());
  return inn;
}

// Everything one forward + inverse + both backward passes produce.
struct Passes {
  RowMat<float> out, back, d_in_fwd, d_in_inv;
  Vec<float> log_det, grad;
};

Passes run(const Inn<float>& inn, const RowMat<float>& x, ThreadPool* pool) {
  const Eigen::Index B = x.rows();
  Rng rng(21);
  const RowMat<float> d_out = random_matrix(rng, B, inn.dim(), 1.0);
  Vec<float> d_ld(B);
  for (Eigen::Index i = 0; i < B; ++i) d_ld[i] = float(rng.normal());
  Passes p;
  p.out.resize(B, inn.dim());
  p.back.resize(B, inn.dim());
  p.d_in_fwd.resize(B, inn.dim());
  p.d_in_inv.resize(B, inn.dim());
  p.log_det.resize(B);
  p.grad = Vec<float>::Zero(inn.num_params());
  Inn<float>::Workspace fw, iw;
  fw.pool = iw.pool = pool;
  inn.forward(x, p.out, fw, p.log_det.data());
  inn.inverse(p.out, p.back, iw);
  RowMatRef<float> d_f(p.d_in_fwd), d_i(p.d_in_inv);
  inn.backward_forward(d_out, d_ld.data(), fw, p.grad.data(), &d_f);
  inn.backward_inverse(d_out, iw, p.grad.data(), &d_i);
  // Without d_in, and accumulating into the same gradient again.
  inn.backward_inverse(d_out, iw, p.grad.data(), nullptr);
  return p;
}

template <typename M>
double rel(const M& a, const M& b) {
  return double((a - b).cwiseAbs().maxCoeff()) / (1.0 + double(b.cwiseAbs().maxCoeff()));
}

TEST(ParallelInn, MatchesOneThreadAndIsReproducible) {
  const Inn<float> inn = random_inn();
  Rng rng(2);
  for (const Eigen::Index batch : {130, 301}) {  // splits of 2 and 3 uneven parts
    const RowMat<float> x = random_matrix(rng, batch, inn.dim(), 0.7);
    const Passes one = run(inn, x, nullptr);
    for (const int threads : {2, 3}) {
      ThreadPool pool(threads);
      const Passes a = run(inn, x, &pool), b = run(inn, x, &pool);
      EXPECT_LT(rel(a.out, one.out), 1e-6) << threads;
      EXPECT_LT(rel(a.back, one.back), 1e-6);
      EXPECT_LT(rel(a.log_det, one.log_det), 1e-6);
      EXPECT_LT(rel(a.d_in_fwd, one.d_in_fwd), 1e-5);
      EXPECT_LT(rel(a.d_in_inv, one.d_in_inv), 1e-5);
      EXPECT_LT(rel(a.grad, one.grad), 1e-5);
      // The gradient really is the sum over all rows (not one part's).
      EXPECT_GT(one.grad.norm(), 0);
      EXPECT_TRUE(a.out == b.out && a.grad == b.grad && a.d_in_inv == b.d_in_inv)
          << "not reproducible on " << threads << " threads";
    }
  }
}

TEST(ParallelInn, SmallBatchesStayOnOneThread) {
  const Inn<float> inn = random_inn();
  Rng rng(5);
  const RowMat<float> x = random_matrix(rng, Inn<float>::kMinRowsPerThread + 10, inn.dim(), 0.7);
  ThreadPool pool(2);
  const Passes a = run(inn, x, &pool), one = run(inn, x, nullptr);
  // Below 2·kMinRowsPerThread rows nothing is split: bit-identical.
  EXPECT_TRUE(a.out == one.out && a.grad == one.grad);
}

}  // namespace
}  // namespace innik
