// INN forward and inverse throughput by subnet width and batch, each beside
// a raw Eigen GEMM chain of exactly the same matrix shapes (every dense layer
// of every subnet of every block, in the same order), so that
//   gemm_ratio = (time of the bare GEMM chain) / (time of the INN pass)
// says how close the INN gets to what this machine's GEMM can do for these
// shapes (1 = all of it; the rest is bias, ReLU, clamp, exp, permutations
// and copies). 4-DOF arm, 6 blocks, 2 hidden layers (the committed models).
//   build/bench/innik_inn_bench [--benchmark_filter=Inverse]
// items_per_second is samples per second on one thread. blas_ratio: the same
// chain through the BLAS's raw cblas_sgemm (the machine's limit). BM_GemmShapes
// measures the rule of innik::gemm (Eigen or BLAS by batch).
#include <benchmark/benchmark.h>

#include <vector>

#include "gemm_chain.hpp"
#include "innik/core/random.hpp"
#include "innik/nn/gemm.hpp"
#include "innik/nn/inn.hpp"

namespace {

using innik::RowMat;
using innik_bench::GemmChain;
using innik_bench::seconds_per_call;

innik::Inn<float> make_inn(int hidden) {
  innik::InnConfig c;
  c.dim = 4;
  c.blocks = 6;
  c.hidden = hidden;
  c.hidden_layers = 2;
  innik::Inn<float> inn(c);
  // Non-zero last layers: a trained net, not the identity it starts as.
  innik::Rng rng(5);
  for (auto& p : inn.params()) p = float(0.05 * rng.normal());
  return inn;
}

void pass(benchmark::State& state, bool inverse) {
  Eigen::setNbThreads(1);
  const int hidden = static_cast<int>(state.range(0));
  const Eigen::Index batch = state.range(1);
  const innik::Inn<float> inn = make_inn(hidden);
  RowMat<float> in(batch, 4), out(batch, 4);
  innik::Rng rng(9);
  for (Eigen::Index i = 0; i < in.size(); ++i) in.data()[i] = float(0.5 * rng.normal());
  innik::Inn<float>::Workspace ws;
  GemmChain chain(4, 6, hidden, batch, 1, 0);
  auto run_inn = [&] {
    if (inverse) {
      inn.inverse(in, out, ws);
    } else {
      inn.forward(in, out, ws);
    }
    benchmark::DoNotOptimize(out.data());
  };
  run_inn();  // sizes the workspace outside the timed loop
  for (auto _ : state) run_inn();
  // Both timed here, back to back, so that the ratio comes from one run.
  const double t_inn = seconds_per_call(run_inn);
  const double t_gemm = seconds_per_call([&] {
    chain.run_eigen();
    benchmark::ClobberMemory();
  });
  state.SetItemsProcessed(state.iterations() * batch);
  state.counters["gemm_ratio"] = t_gemm / t_inn;
  state.counters["gemm_us"] = t_gemm * 1e6;
  state.counters["inn_us"] = t_inn * 1e6;
#ifdef INNIK_BENCH_HAS_BLAS
  const double t_blas = seconds_per_call([&] {
    chain.run_blas();
    benchmark::ClobberMemory();
  });
  state.counters["blas_ratio"] = t_blas / t_inn;
  state.counters["blas_us"] = t_blas * 1e6;
#endif
}

void BM_InnInverse(benchmark::State& state) { pass(state, true); }
void BM_InnForward(benchmark::State& state) { pass(state, false); }

void shapes(benchmark::internal::Benchmark* b) {
  for (int width : {128, 256, 512}) {
    for (int batch : {1, 10, 100, 10000}) b->Args({width, batch});
  }
  b->ArgNames({"width", "batch"});
  b->Unit(benchmark::kMicrosecond);
}
BENCHMARK(BM_InnInverse)->Apply(shapes);
BENCHMARK(BM_InnForward)->Apply(shapes);

// The rule of innik::gemm: one product x·W, xᵀ·G or G·Wᵀ of a hidden layer
// (width × width) at each batch, through Eigen and through the BLAS
// (counter blas_speedup = Eigen time / BLAS time; > 1: the BLAS wins).
void BM_GemmShapes(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const Eigen::Index batch = state.range(1);
  const int form = static_cast<int>(state.range(2));  // 0: x·W, 1: xᵀ·G, 2: G·Wᵀ
  const RowMat<float> x = RowMat<float>::Constant(batch, width, 0.5f);
  const RowMat<float> w = RowMat<float>::Constant(width, width, 0.01f);
  RowMat<float> c(form == 1 ? width : batch, width);
  auto product = [&] {
    innik::gemm<float>(form == 1, x, form == 2, form == 1 ? x : w, form == 1, c);
    benchmark::ClobberMemory();
  };
  for (auto _ : state) product();
  innik::set_gemm_backend(innik::GemmBackend::kEigen);
  const double t_eigen = seconds_per_call(product, 0.1);
  innik::set_gemm_backend(innik::GemmBackend::kBlas);
  const double t_blas = seconds_per_call(product, 0.1);
  innik::set_gemm_backend(innik::GemmBackend::kAuto);
  const double flops = 2.0 * double(batch) * width * width;
  state.counters["eigen_gflops"] = flops / t_eigen * 1e-9;
  state.counters["blas_gflops"] = flops / t_blas * 1e-9;
  state.counters["blas_speedup"] = t_eigen / t_blas;
}
BENCHMARK(BM_GemmShapes)
    ->ArgsProduct({{128, 256, 512}, {1, 10, 32, 100, 500}, {0, 1, 2}})
    ->ArgNames({"width", "batch", "form"})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
