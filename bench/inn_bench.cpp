// INN forward and inverse throughput by subnet width and batch, each beside
// a raw Eigen GEMM chain of exactly the same matrix shapes (every dense layer
// of every subnet of every block, in the same order), so that
//   gemm_ratio = (time of the bare GEMM chain) / (time of the INN pass)
// says how close the INN gets to what this machine's GEMM can do for these
// shapes (1 = all of it; the rest is bias, ReLU, clamp, exp, permutations
// and copies). 4-DOF arm, 6 blocks, 2 hidden layers (the committed models).
//   build/bench/innik_inn_bench [--benchmark_filter=Inverse]
// items_per_second is samples per second on one thread.
#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>
#include <vector>

#include "innik/core/random.hpp"
#include "innik/nn/inn.hpp"

namespace {

// CPU time of the calling thread: robust to other load on a shared machine,
// where wall time is not (these loops are single-threaded).
double thread_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

using innik::RowMat;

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

// The GEMMs of one pass: per block two subnets (d2 -> 2·d1 and d1 -> 2·d2),
// each in -> hidden -> hidden -> out, with weights of the same shapes.
class GemmChain {
 public:
  GemmChain(int dim, int blocks, int hidden, Eigen::Index batch) {
    const int d1 = dim / 2, d2 = dim - d1;
    for (int k = 0; k < blocks; ++k) {
      for (int in : {d2, d1}) {
        const int sizes[] = {in, hidden, hidden, in == d2 ? 2 * d1 : 2 * d2};
        for (int l = 0; l < 3; ++l) {
          inputs_.push_back(RowMat<float>::Constant(batch, sizes[l], 0.5f));
          weights_.push_back(RowMat<float>::Constant(sizes[l], sizes[l + 1], 0.01f));
          outputs_.emplace_back(batch, sizes[l + 1]);
        }
      }
    }
  }
  void run() {
    for (std::size_t i = 0; i < weights_.size(); ++i) {
      outputs_[i].noalias() = inputs_[i] * weights_[i];
    }
  }

 private:
  std::vector<RowMat<float>> inputs_, weights_, outputs_;
};

// Thread CPU seconds per call of f, over at least min_seconds of it.
template <typename F>
double seconds_per_call(F&& f, double min_seconds = 0.2) {
  f();  // warm
  std::int64_t calls = 0;
  const double t0 = thread_seconds();
  double elapsed = 0;
  do {
    for (int i = 0; i < 4; ++i) f();
    calls += 4;
    elapsed = thread_seconds() - t0;
  } while (elapsed < min_seconds);
  return elapsed / double(calls);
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
  GemmChain chain(4, 6, hidden, batch);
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
    chain.run();
    benchmark::ClobberMemory();
  });
  state.SetItemsProcessed(state.iterations() * batch);
  state.counters["gemm_ratio"] = t_gemm / t_inn;
  state.counters["gemm_us"] = t_gemm * 1e6;
  state.counters["inn_us"] = t_inn * 1e6;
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

}  // namespace

BENCHMARK_MAIN();
