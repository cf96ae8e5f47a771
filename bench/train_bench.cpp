// One training step (loss, forward + backward, Adam) at the paper's batch of
// 500, by subnet width; 4-DOF arm, 6 blocks, 2 hidden layers. INN 2: the
// literal ex-post loss and the committed models' recipe (+ reconstruction +
// cycle); INN 1: the bidirectional MMD loss with its reconstruction term.
//   build/bench/innik_train_bench [--benchmark_filter=Literal]
// BM_TrainStep*: one thread; items_per_second is training samples per
// second; beside it, from thread CPU time in the same run,
//   gemm_ratio = (bare Eigen GEMM chain of the step's shapes) / step,
//   blas_ratio = (the same chain through the BLAS's raw sgemm) / step.
// BM_TrainThreads*: the step on 1 and on 2 threads (data-parallel passes),
// interleaved rounds of wall time; speedup = 1-thread time / 2-thread time.
// BM_TrainThreadsConditionalPanda: the same for the conditional INN's NLL
// at Panda's shapes.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "gemm_chain.hpp"
#include "innik/core/thread_pool.hpp"
#include "innik/data/dataset.hpp"
#include "innik/train/bidirectional.hpp"
#include "innik/train/conditional_loss.hpp"
#include "innik/train/losses.hpp"
#include "innik/train/optim.hpp"

namespace {

using innik_bench::seconds_per_call;
using innik_bench::wall_seconds;

enum class Recipe { kLiteral, kExPost, kBidirectional };

// A network, data and workspaces for repeated steps of one recipe.
class TrainCase {
 public:
  static constexpr int kBatch = 500;
  TrainCase(int hidden, Recipe recipe)
      : recipe_(recipe),
        inn_(config(hidden)),
        arm_(innik::paper_arm(4)),
        adam_(inn_.num_params(), {}) {
    innik::DatasetOptions data_options;
    data_options.samples = 20 * kBatch + 2;
    data_options.validation = data_options.test = 1;
    const innik::DataSplits data =
        innik::generate_dataset(arm_, innik::JointPrior::paper(4), data_options);
    theta_ = data.train.theta.cast<float>();
    pose_ = data.train.pose.cast<float>();
    if (recipe == Recipe::kExPost) {
      weights_.reconstruction = 1;
      weights_.cycle = 1;
    }
    bidirectional_.w_reconstruction = 1;
    noise_.resize(kBatch, 2);
    innik::Rng rng(3);
    for (Eigen::Index i = 0; i < noise_.size(); ++i) noise_.data()[i] = float(rng.normal());
    grad_.resize(inn_.num_params());
  }
  // Passes through the network and back-propagations per step.
  int forward_passes() const { return recipe_ == Recipe::kLiteral ? 1 : 3; }
  int backward_passes() const { return forward_passes(); }
  int hidden() const { return inn_.config().hidden; }

  void set_pool(innik::ThreadPool* pool) {
    ws_.forward.pool = ws_.inverse.pool = ws_.cycle.pool = pool;
    bws_.forward.pool = bws_.inverse.pool = pool;
  }
  void step() {
    grad_.setZero();
    const auto th = theta_.middleRows(b_ * kBatch, kBatch);
    const auto x = pose_.middleRows(b_ * kBatch, kBatch);
    const double total =
        recipe_ == Recipe::kBidirectional
            ? innik::bidirectional_loss<float>(inn_, th, x, noise_, bidirectional_, 1.0, bws_,
                                               grad_.data())
                  .total
            : innik::expost_loss<float>(inn_, th, x, weights_, ws_, grad_.data(), &arm_).total;
    benchmark::DoNotOptimize(total);
    adam_.step(inn_.params().data(), grad_.data(), 1e-4);
    b_ = (b_ + 1) % 20;
  }
  Eigen::Index num_params() const { return inn_.num_params(); }

 private:
  static innik::InnConfig config(int hidden) {
    innik::InnConfig c;
    c.dim = 4;
    c.hidden = hidden;
    return c;
  }
  Recipe recipe_;
  innik::Inn<float> inn_;
  innik::PlanarChain arm_;
  innik::Adam adam_;
  innik::RowMat<float> theta_, pose_, noise_;
  innik::ExPostLossWeights weights_;
  innik::ExPostLossWorkspace<float> ws_;
  innik::BidirectionalLossOptions bidirectional_;
  innik::BidirectionalWorkspace<float> bws_;
  innik::Vec<float> grad_;
  int b_ = 0;
};

void train_step(benchmark::State& state, Recipe recipe) {
  Eigen::setNbThreads(1);
  TrainCase c(static_cast<int>(state.range(0)), recipe);
  for (auto _ : state) c.step();
  // Ratios from thread CPU time, measured back to back in this run.
  const double t_step = seconds_per_call([&] { c.step(); });
  innik_bench::GemmChain chain(4, 6, c.hidden(), TrainCase::kBatch, c.forward_passes(),
                               c.backward_passes());
  const double t_eigen = seconds_per_call([&] {
    chain.run_eigen();
    benchmark::ClobberMemory();
  });
  state.SetItemsProcessed(state.iterations() * TrainCase::kBatch);
  state.counters["params"] = static_cast<double>(c.num_params());
  state.counters["step_ms"] = t_step * 1e3;
  state.counters["cpu_samples_per_s"] = TrainCase::kBatch / t_step;
  state.counters["gemm_ratio"] = t_eigen / t_step;
#ifdef INNIK_BENCH_HAS_BLAS
  const double t_blas = seconds_per_call([&] {
    chain.run_blas();
    benchmark::ClobberMemory();
  });
  state.counters["blas_ratio"] = t_blas / t_step;
#endif
}

// Wall time of step(threads) on 1 and on 2 threads, in alternating rounds
// (so that both see the same load); medians of the rounds into the
// counters one_thread_ms, two_threads_ms and speedup.
template <typename Step>
void time_thread_rounds(benchmark::State& state, Step step) {
  std::vector<double> one, two;
  for (int round = 0; round < 7; ++round) {
    for (int threads : {1, 2}) {
      step(threads);  // resizes the workspaces for this split
      const double t0 = wall_seconds();
      for (int i = 0; i < 3; ++i) step(threads);
      (threads == 1 ? one : two).push_back((wall_seconds() - t0) / 3);
    }
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  state.counters["one_thread_ms"] = median(one) * 1e3;
  state.counters["two_threads_ms"] = median(two) * 1e3;
  state.counters["speedup"] = median(one) / median(two);
}

void train_threads(benchmark::State& state, Recipe recipe) {
  Eigen::setNbThreads(1);
  TrainCase c(static_cast<int>(state.range(0)), recipe);
  innik::ThreadPool pool(2);
  c.set_pool(&pool);
  for (auto _ : state) c.step();
  state.SetItemsProcessed(state.iterations() * TrainCase::kBatch);
  time_thread_rounds(state, [&](int threads) {
    c.set_pool(threads == 2 ? &pool : nullptr);
    c.step();
  });
}

// The conditional INN's NLL step (forward, backward, Adam) at
// models/panda-conditional.innik's shapes: 7 joints padded to 8, 9 pose
// features, 8 blocks of 2×256 subnets, batch 500; random rows (the cost does
// not depend on the values). items_per_second: samples/s on 2 threads.
void BM_TrainThreadsConditionalPanda(benchmark::State& state) {
  innik::ConditionalInnConfig k;
  k.dof = 7;
  k.dim = innik::conditional_width(k.dof);
  k.cond_dim = 9;
  k.blocks = 8;
  k.hidden = 256;
  innik::ConditionalInn<float> net(k);
  constexpr int kBatch = 500;
  innik::RowMat<float> theta(kBatch, k.dim), cond(kBatch, k.cond_dim);
  innik::Rng rng(3);
  for (Eigen::Index i = 0; i < theta.size(); ++i) theta.data()[i] = float(rng.normal());
  for (Eigen::Index i = 0; i < cond.size(); ++i) cond.data()[i] = float(rng.normal());
  innik::Adam adam(net.num_params(), {});
  innik::Vec<float> grad(net.num_params());
  innik::ThreadPool pool(2);
  innik::ConditionalLossWorkspace<float> one, two;
  two.pool = &pool;
  auto step = [&](int threads) {
    grad.setZero();
    const auto parts =
        innik::conditional_nll<float>(net, theta, cond, threads == 2 ? two : one, grad.data());
    benchmark::DoNotOptimize(parts.total);
    adam.step(net.params().data(), grad.data(), 1e-5, threads == 2 ? &pool : nullptr);
  };
  for (auto _ : state) step(2);
  state.SetItemsProcessed(state.iterations() * kBatch);
  state.counters["params"] = static_cast<double>(net.num_params());
  time_thread_rounds(state, step);
  // Thread CPU time (little affected by other jobs' load) of the 1-thread
  // step and of its Adam update (13 % of it: on one thread it would bound
  // 2 threads' speedup at 1.77, so it runs on the pool too).
  const double t_step = seconds_per_call([&] { step(1); });
  const double t_adam =
      seconds_per_call([&] { adam.step(net.params().data(), grad.data(), 1e-5); });
  state.counters["step_cpu_ms"] = t_step * 1e3;
  state.counters["adam_cpu_ms"] = t_adam * 1e3;
}

void BM_TrainStepExPostLiteral(benchmark::State& state) { train_step(state, Recipe::kLiteral); }
void BM_TrainStepExPost(benchmark::State& state) { train_step(state, Recipe::kExPost); }
void BM_TrainStepBidirectional(benchmark::State& state) {
  train_step(state, Recipe::kBidirectional);
}
void BM_TrainThreadsExPostLiteral(benchmark::State& state) {
  train_threads(state, Recipe::kLiteral);
}
void BM_TrainThreadsExPost(benchmark::State& state) { train_threads(state, Recipe::kExPost); }
void BM_TrainThreadsBidirectional(benchmark::State& state) {
  train_threads(state, Recipe::kBidirectional);
}
BENCHMARK(BM_TrainStepExPostLiteral)->Arg(128)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TrainStepExPost)->Arg(128)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TrainStepBidirectional)->Arg(128)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TrainThreadsExPostLiteral)
    ->Arg(128)
    ->Arg(512)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_TrainThreadsExPost)->Arg(512)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TrainThreadsBidirectional)->Arg(512)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TrainThreadsConditionalPanda)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
