// Forward kinematics, Jacobian and dataset generation throughput.
//   build/bench/innik_kinematics_bench
#include <benchmark/benchmark.h>

#include "innik/data/dataset.hpp"

namespace {

void BM_PlanarForwardJacobian(benchmark::State& state) {
  const int dof = static_cast<int>(state.range(0));
  const innik::PlanarChain arm = innik::paper_arm(dof);
  innik::Rng rng(1);
  std::vector<double> thetas(1024 * dof);
  for (double& t : thetas) t = 0.5 * rng.normal();
  double pose[2], J[2 * 64];
  std::size_t i = 0;
  for (auto _ : state) {
    arm.evaluate(&thetas[(i++ % 1024) * dof], pose, J);
    benchmark::DoNotOptimize(J);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PlanarForwardJacobian)->Arg(4)->Arg(6);

void BM_GenerateDataset(benchmark::State& state) {
  const innik::PlanarChain arm = innik::paper_arm(6);
  const innik::JointPrior prior = innik::JointPrior::paper(6);
  innik::DatasetOptions options;  // paper size, 2^20 samples
  options.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    auto data = innik::generate_dataset(arm, prior, options);
    benchmark::DoNotOptimize(data.train.theta.data());
  }
  state.SetItemsProcessed(state.iterations() * options.samples);
}
BENCHMARK(BM_GenerateDataset)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
