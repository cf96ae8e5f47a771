#include "innik/nn/gemm.hpp"

#include <strings.h>
#include <atomic>
#include <cstring>

#include <type_traits>

#ifdef INNIK_HAS_OPENBLAS
#include <cblas.h>
#endif

namespace innik {
namespace {

std::atomic<GemmBackend> g_backend{GemmBackend::kAuto};

// The fewest result columns of a product kAuto hands to the BLAS (see
// use_blas).
constexpr Eigen::Index kBlasMinColumns = 16;

template <typename T>
void eigen_gemm(bool ta, const ConstRowMatRef<T>& a, bool tb, const ConstRowMatRef<T>& b,
                bool accumulate, RowMatRef<T>& c) {
  // One branch per form: each is a single Eigen product, no temporaries.
  if (accumulate) {
    if (!ta && !tb) c.noalias() += a * b;
    if (ta && !tb) c.noalias() += a.transpose() * b;
    if (!ta && tb) c.noalias() += a * b.transpose();
    if (ta && tb) c.noalias() += a.transpose() * b.transpose();
  } else {
    if (!ta && !tb) c.noalias() = a * b;
    if (ta && !tb) c.noalias() = a.transpose() * b;
    if (!ta && tb) c.noalias() = a * b.transpose();
    if (ta && tb) c.noalias() = a.transpose() * b.transpose();
  }
}

#ifdef INNIK_HAS_OPENBLAS
// OpenBLAS picks its kernels at load time (or from OPENBLAS_CORETYPE); only
// its AVX-512 kernels beat Eigen's AVX-512 ones at this network's shapes
// (with its AVX2 "Haswell" kernels Eigen was ahead or level at every width:
// docs/performance.md), so the BLAS is used when its kernels are at least
// as wide as Eigen's packets.
struct BlasInfo {
  bool wide = false;
  std::string name;
};

const BlasInfo& blas_info() {
  static const BlasInfo info = [] {
    // Our threads split the batch; an OpenBLAS team inside each of them
    // would oversubscribe the cores. Process-wide, set once.
    openblas_set_num_threads(1);
    BlasInfo i;
    const char* core = openblas_get_corename();
    i.name = std::string("OpenBLAS ") + OPENBLAS_VERSION + " " + (core ? core : "?");
    const bool avx512 = core && (!strcasecmp(core, "SkylakeX") || !strcasecmp(core, "Cooperlake") ||
                                 !strcasecmp(core, "SapphireRapids"));
    const int blas_floats = avx512 ? 16 : 8;
    i.wide = blas_floats >= Eigen::internal::packet_traits<float>::size;
    return i;
  }();
  return info;
}

bool use_blas(const ConstRowMatRef<float>& a, Eigen::Index c_cols) {
  const GemmBackend backend = g_backend.load(std::memory_order_relaxed);
  if (backend == GemmBackend::kEigen) return false;
  const bool wide = blas_info().wide;  // also sets the thread count, once
  if (backend == GemmBackend::kBlas) return true;
  // a is the batch in all three forms: x in x·W and xᵀ·G, G in G·Wᵀ.
  // Thin results (a subnet's last layer, n = 2·d) stay with Eigen: OpenBLAS
  // 0.3.21's AVX-512 small-n path mallocs on every call, and the training
  // step must not allocate (tests/solve/no_alloc_test.cpp); those products
  // are a few per cent of the work.
  return a.rows() >= kBlasMinBatch && c_cols >= kBlasMinColumns && wide;
}
#endif

}  // namespace

void set_gemm_backend(GemmBackend backend) { g_backend.store(backend); }
GemmBackend gemm_backend() { return g_backend.load(); }

bool blas_available() {
#ifdef INNIK_HAS_OPENBLAS
  return true;
#else
  return false;
#endif
}

std::string blas_name() {
#ifdef INNIK_HAS_OPENBLAS
  return blas_info().name;
#else
  return "none";
#endif
}

template <typename T>
void gemm(bool trans_a, const NoDeduce<ConstRowMatRef<T>>& a, bool trans_b,
          const NoDeduce<ConstRowMatRef<T>>& b, bool accumulate, NoDeduce<RowMatRef<T>> c) {
  const Eigen::Index m = c.rows(), n = c.cols(), k = trans_a ? a.rows() : a.cols();
  if (m == 0 || n == 0) return;
#ifdef INNIK_HAS_OPENBLAS
  if constexpr (std::is_same_v<T, float>) {
    // cblas needs each row stride >= its row length (a one-row Ref may
    // report less).
    const bool strides_ok =
        a.outerStride() >= a.cols() && b.outerStride() >= b.cols() && c.outerStride() >= n;
    if (k > 0 && strides_ok && use_blas(a, n)) {
      cblas_sgemm(CblasRowMajor, trans_a ? CblasTrans : CblasNoTrans,
                  trans_b ? CblasTrans : CblasNoTrans, int(m), int(n), int(k), 1.0f, a.data(),
                  int(a.outerStride()), b.data(), int(b.outerStride()), accumulate ? 1.0f : 0.0f,
                  c.data(), int(c.outerStride()));
      return;
    }
  }
#endif
  (void)k;
  eigen_gemm<T>(trans_a, a, trans_b, b, accumulate, c);
}

template void gemm<float>(bool, const ConstRowMatRef<float>&, bool, const ConstRowMatRef<float>&,
                          bool, RowMatRef<float>);
template void gemm<double>(bool, const ConstRowMatRef<double>&, bool, const ConstRowMatRef<double>&,
                           bool, RowMatRef<double>);

}  // namespace innik
