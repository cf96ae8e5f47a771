// Every dense product of the network, in one place:
//   c = op(a)·op(b)   or   c += op(a)·op(b),   op(x) = x or xᵀ,
// row-major operands (blocks with any row stride bind without copies).
//
// Float products over a batch of at least kBlasMinBatch rows go to the BLAS
// (OpenBLAS's cblas_sgemm) when innik was built with it (INNIK_BLAS, on by
// default) and when its kernels are at least as wide as Eigen's; the rest
// (small batches: the solve path; double: the gradient checks) stay with
// Eigen's own kernels, which win there. docs/performance.md has the
// measurements behind the rule (bench/inn_bench.cpp, BM_Gemm*).
#pragma once

#include <string>

#include "innik/core/matrix.hpp"

namespace innik {

// Which kernels gemm() uses: kAuto is the rule above; the others force one
// side (tests compare them, benchmarks measure them). Process-wide.
enum class GemmBackend { kAuto, kEigen, kBlas };
void set_gemm_backend(GemmBackend backend);
GemmBackend gemm_backend();

// True when the BLAS is built in; blas_name() says which and its kernels
// ("OpenBLAS 0.3.21 Cooperlake"), or "none".
bool blas_available();
std::string blas_name();

// The batch size (rows of a forward product; the inner size of a weight
// gradient's product) from which kAuto hands float products to the BLAS.
inline constexpr Eigen::Index kBlasMinBatch = 32;

// c (= or +=) op(a)·op(b); c must not alias a or b. The BLAS runs
// single-threaded: parallelism comes from the data-parallel passes.
template <typename T>
void gemm(bool trans_a, const NoDeduce<ConstRowMatRef<T>>& a, bool trans_b,
          const NoDeduce<ConstRowMatRef<T>>& b, bool accumulate, NoDeduce<RowMatRef<T>> c);

}  // namespace innik
