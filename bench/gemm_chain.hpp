// The bare GEMMs of INN passes, for the benchmarks' ratios: every dense
// layer of both subnets of every block, in the order the passes run them,
// with the same shapes, through Eigen's products ("today's" kernels) or
// through the BLAS's raw cblas_sgemm (the machine's limit for the shapes).
//   time(chain) / time(INN work) = the share of the GEMMs' speed reached.
#pragma once

#include <ctime>
#include <vector>

#ifdef INNIK_BENCH_HAS_BLAS
#include <cblas.h>
#endif

#include "innik/core/matrix.hpp"

namespace innik_bench {

using innik::RowMat;

// CPU time of the calling thread: robust to other load on a shared machine.
inline double thread_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

inline double wall_seconds() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// Thread CPU seconds per call of f, over at least min_seconds of it.
template <typename F>
double seconds_per_call(F&& f, double min_seconds = 0.2) {
  f();  // warm
  long calls = 0;
  const double t0 = thread_seconds();
  double elapsed = 0;
  do {
    for (int i = 0; i < 2; ++i) f();
    calls += 2;
    elapsed = thread_seconds() - t0;
  } while (elapsed < min_seconds);
  return elapsed / double(calls);
}

class GemmChain {
 public:
  // forward_passes passes through the network (x·W per layer), and
  // backward_passes back-propagations (xᵀ·G added to dW and G·Wᵀ per layer).
  GemmChain(int dim, int blocks, int hidden, Eigen::Index batch, int forward_passes,
            int backward_passes) {
    const int d1 = dim / 2, d2 = dim - d1;
    for (int pass = 0; pass < forward_passes + backward_passes; ++pass) {
      const bool backward = pass >= forward_passes;
      for (int k = 0; k < blocks; ++k) {
        for (int in : {d2, d1}) {
          const int sizes[] = {in, hidden, hidden, in == d2 ? 2 * d1 : 2 * d2};
          for (int l = 0; l < 3; ++l) {
            const int a = sizes[l], b = sizes[l + 1];
            if (!backward) {
              add(false, false, batch, a, a, b, batch, b, false);
            } else {
              add(true, false, batch, a, batch, b, a, b, true);   // dW += xᵀ G
              add(false, true, batch, b, a, b, batch, a, false);  // dx = G Wᵀ
            }
          }
        }
      }
    }
  }

  void run_eigen() {
    for (Op& o : ops_) {
      if (!o.ta && !o.tb) o.c.noalias() = o.a * o.b;
      if (o.ta) o.c.noalias() += o.a.transpose() * o.b;
      if (o.tb) o.c.noalias() = o.a * o.b.transpose();
    }
  }

#ifdef INNIK_BENCH_HAS_BLAS
  void run_blas() {
    for (Op& o : ops_) {
      const int m = int(o.c.rows()), n = int(o.c.cols()), k = int(o.ta ? o.a.rows() : o.a.cols());
      cblas_sgemm(CblasRowMajor, o.ta ? CblasTrans : CblasNoTrans, o.tb ? CblasTrans : CblasNoTrans,
                  m, n, k, 1.0f, o.a.data(), int(o.a.cols()), o.b.data(), int(o.b.cols()),
                  o.accumulate ? 1.0f : 0.0f, o.c.data(), n);
    }
  }
#endif

 private:
  struct Op {
    bool ta, tb, accumulate;
    RowMat<float> a, b, c;
  };
  void add(bool ta, bool tb, Eigen::Index ar, Eigen::Index ac, Eigen::Index br, Eigen::Index bc,
           Eigen::Index cr, Eigen::Index cc, bool accumulate) {
    ops_.push_back({ta, tb, accumulate, RowMat<float>::Constant(ar, ac, 0.5f),
                    RowMat<float>::Constant(br, bc, 0.01f), RowMat<float>::Zero(cr, cc)});
  }
  std::vector<Op> ops_;
};

}  // namespace innik_bench
