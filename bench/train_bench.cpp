// One training step (loss, forward + backward, Adam) at the paper's batch of
// 500, by subnet width; 4-DOF arm, 6 blocks, 2 hidden layers. INN 2: the
// literal ex-post loss and the committed models' recipe (+ reconstruction +
// cycle); INN 1: the bidirectional MMD loss with its reconstruction term.
//   build/bench/innik_train_bench [--benchmark_filter=Literal]
// items_per_second is training samples per second on one thread.
#include <benchmark/benchmark.h>

#include "innik/data/dataset.hpp"
#include "innik/train/bidirectional.hpp"
#include "innik/train/losses.hpp"
#include "innik/train/optim.hpp"

namespace {

enum class Recipe { kLiteral, kExPost, kBidirectional };

void train_step(benchmark::State& state, Recipe recipe) {
  Eigen::setNbThreads(1);
  const int hidden = static_cast<int>(state.range(0));
  const int batch = 500;
  innik::InnConfig config;
  config.dim = 4;
  config.hidden = hidden;
  innik::Inn<float> inn(config);
  const innik::PlanarChain arm = innik::paper_arm(4);
  innik::DatasetOptions data_options;
  data_options.samples = 20 * batch + 2;
  data_options.validation = data_options.test = 1;
  const innik::DataSplits data =
      innik::generate_dataset(arm, innik::JointPrior::paper(4), data_options);
  const innik::RowMat<float> theta = data.train.theta.cast<float>();
  const innik::RowMat<float> pose = data.train.pose.cast<float>();
  innik::ExPostLossWeights weights;
  if (recipe == Recipe::kExPost) {
    weights.reconstruction = 1;
    weights.cycle = 1;
  }
  innik::ExPostLossWorkspace<float> ws;
  innik::BidirectionalLossOptions bidirectional;
  bidirectional.w_reconstruction = 1;
  innik::BidirectionalWorkspace<float> bws;
  innik::RowMat<float> noise(batch, 2);
  innik::Rng rng(3);
  for (Eigen::Index i = 0; i < noise.size(); ++i) noise.data()[i] = float(rng.normal());
  innik::Vec<float> grad(inn.num_params());
  innik::Adam adam(inn.num_params(), {});
  int b = 0;
  for (auto _ : state) {
    grad.setZero();
    const auto th = theta.middleRows(b * batch, batch);
    const auto x = pose.middleRows(b * batch, batch);
    const double total =
        recipe == Recipe::kBidirectional
            ? innik::bidirectional_loss<float>(inn, th, x, noise, bidirectional, 1.0, bws,
                                               grad.data())
                  .total
            : innik::expost_loss<float>(inn, th, x, weights, ws, grad.data(), &arm).total;
    benchmark::DoNotOptimize(total);
    adam.step(inn.params().data(), grad.data(), 1e-4);
    b = (b + 1) % 20;
  }
  state.SetItemsProcessed(state.iterations() * batch);
  state.counters["params"] = static_cast<double>(inn.num_params());
}

void BM_TrainStepExPostLiteral(benchmark::State& state) { train_step(state, Recipe::kLiteral); }
void BM_TrainStepExPost(benchmark::State& state) { train_step(state, Recipe::kExPost); }
void BM_TrainStepBidirectional(benchmark::State& state) {
  train_step(state, Recipe::kBidirectional);
}
BENCHMARK(BM_TrainStepExPostLiteral)->Arg(128)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TrainStepExPost)->Arg(128)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TrainStepBidirectional)->Arg(128)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
