// innik::gemm: the BLAS path and Eigen's path give the same products (to
// float rounding) in every form the network uses, on strided blocks, with
// and without accumulation; the rule sends small batches to Eigen.
#include "innik/nn/gemm.hpp"

#include <gtest/gtest.h>

#include "innik/core/random.hpp"

namespace innik {
namespace {

template <typename T>
RowMat<T> random_matrix(Rng& rng, Eigen::Index rows, Eigen::Index cols) {
  RowMat<T> m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = T(rng.normal());
  return m;
}

class BackendGuard {
 public:
  explicit BackendGuard(GemmBackend b) { set_gemm_backend(b); }
  ~BackendGuard() { set_gemm_backend(GemmBackend::kAuto); }
};

// op(a)·op(b) in double, the reference.
RowMat<double> reference(bool ta, const RowMat<float>& a, bool tb, const RowMat<float>& b) {
  const RowMat<double> ad = a.cast<double>(), bd = b.cast<double>();
  const RowMat<double> l = ta ? RowMat<double>(ad.transpose()) : ad;
  const RowMat<double> r = tb ? RowMat<double>(bd.transpose()) : bd;
  return l * r;
}

struct Form {
  bool ta, tb;
};

TEST(Gemm, BlasAndEigenAgreeOnEveryFormAndBlock) {
  Rng rng(11);
  for (const Form f : {Form{false, false}, Form{true, false}, Form{false, true}}) {
    for (const Eigen::Index batch : {1, 7, 33, 200}) {
      const Eigen::Index in = 5, out = 24;
      // x·W: (batch×in)(in×out); xᵀ·G: (batch×in)ᵀ(batch×out); G·Wᵀ: (batch×out)(in×out)ᵀ.
      const Eigen::Index ar = batch, ac = f.tb ? out : in;
      const Eigen::Index br = f.ta ? batch : in, bc = out;
      // Operands are right-hand column blocks of wider matrices: row
      // strides differ from row lengths, as in the coupling blocks.
      const RowMat<float> wide_a = random_matrix<float>(rng, ar, ac + 3);
      const RowMat<float> wide_b = random_matrix<float>(rng, br, bc + 2);
      const RowMat<float> a = wide_a.rightCols(ac), b = wide_b.rightCols(bc);
      const Eigen::Index cr = f.ta ? ac : ar, cc = f.tb ? br : bc;
      const RowMat<float> start = random_matrix<float>(rng, cr, cc + 4);
      for (const bool accumulate : {false, true}) {
        RowMat<double> want = reference(f.ta, a, f.tb, b);
        if (accumulate) want += start.rightCols(cc).cast<double>();
        for (const GemmBackend backend : {GemmBackend::kEigen, GemmBackend::kBlas}) {
          BackendGuard guard(backend);
          RowMat<float> c = start;
          gemm<float>(f.ta, wide_a.rightCols(ac), f.tb, wide_b.rightCols(bc), accumulate,
                      c.rightCols(cc));
          const double err = (c.rightCols(cc).cast<double>() - want).cwiseAbs().maxCoeff();
          EXPECT_LT(err, 1e-4 * (1 + want.cwiseAbs().maxCoeff()))
              << "ta " << f.ta << " tb " << f.tb << " batch " << batch << " accumulate "
              << accumulate << " backend " << int(backend);
          // The columns left of the block are untouched.
          EXPECT_TRUE(c.leftCols(4) == start.leftCols(4));
        }
      }
    }
  }
}

TEST(Gemm, DoubleStaysExact) {
  Rng rng(3);
  const RowMat<double> a = random_matrix<double>(rng, 40, 6), b = random_matrix<double>(rng, 6, 9);
  BackendGuard guard(GemmBackend::kBlas);  // double never goes to the BLAS
  RowMat<double> c(40, 9);
  gemm<double>(false, a, false, b, false, c);
  EXPECT_LT((c - a * b).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(Gemm, ReportsItsBackend) {
  EXPECT_EQ(gemm_backend(), GemmBackend::kAuto);
  if (blas_available()) {
    EXPECT_NE(blas_name().find("OpenBLAS"), std::string::npos) << blas_name();
  } else {
    EXPECT_EQ(blas_name(), "none");
  }
}

}  // namespace
}  // namespace innik
