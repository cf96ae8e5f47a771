// Refinement of one seed: ceres::TinySolver against the full ceres::Solve on
// the same seeds (0.3 rad per joint off an exact solution of the 4-DOF arm),
// beside one Newton–Raphson iteration run from the same seeds.
//   build/bench/innik_refine_bench
#include <benchmark/benchmark.h>

#include "innik/solve/newton.hpp"
#include "innik/solve/refine.hpp"

namespace {

struct Seeds {
  innik::PlanarChain arm = innik::paper_arm(4);
  std::vector<Eigen::Vector4d> seeds;
  std::vector<Eigen::Vector2d> poses;
  Seeds() {
    innik::Rng rng(3);
    for (int i = 0; i < 1000; ++i) {
      Eigen::Vector4d theta, seed;
      for (int j = 0; j < 4; ++j) theta[j] = 0.5 * rng.normal();
      for (int j = 0; j < 4; ++j) seed[j] = theta[j] + 0.3 * rng.normal();
      poses.push_back(arm.forward(theta));
      seeds.push_back(seed);
    }
  }
};

void refine_seeds(benchmark::State& state, innik::RefineBackend backend) {
  static const Seeds s;
  innik::RefineOptions o;
  o.backend = backend;
  Eigen::Vector4d out;
  std::size_t i = 0, converged = 0, runs = 0;
  for (auto _ : state) {
    const auto r =
        innik::refine(s.arm, nullptr, s.poses[i].data(), s.seeds[i].data(), out.data(), o);
    converged += r.converged;
    ++runs;
    i = (i + 1) % s.seeds.size();
  }
  state.counters["converged"] = double(converged) / double(runs);
}

void BM_RefineTinySolver(benchmark::State& state) {
  refine_seeds(state, innik::RefineBackend::kTinySolver);
}
void BM_RefineCeresSolve(benchmark::State& state) {
  refine_seeds(state, innik::RefineBackend::kCeresSolve);
}
BENCHMARK(BM_RefineTinySolver)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RefineCeresSolve)->Unit(benchmark::kMicrosecond);

void BM_NewtonRaphsonFromSameSeeds(benchmark::State& state) {
  static const Seeds s;
  const innik::NewtonRaphsonSolver nr(std::make_shared<innik::PlanarChain>(s.arm),
                                      innik::JointPrior::paper(4));
  Eigen::Vector4d out;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(nr.iterate(s.poses[i].data(), s.seeds[i].data(), out.data()));
    i = (i + 1) % s.seeds.size();
  }
}
BENCHMARK(BM_NewtonRaphsonFromSameSeeds)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
