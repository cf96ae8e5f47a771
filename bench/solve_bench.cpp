// solve(pose, k) latency beside Newton–Raphson for the same k, and
// solve_batch on 1 and 2 threads, cycling through 1000 test poses the model
// never saw. The model is the default one, models/planar4-expost-w32.innik,
// unless INNIK_BENCH_MODEL names another file.
//   build/bench/innik_solve_bench [--benchmark_filter=...]
// items_per_second counts solutions. BM_PerSolutionVsNewton times both
// solvers back to back in one run and prints
//   ratio_to_nr = (INN seeds + refinement, per solution) / (one NR solve)
// (thread CPU time) with each one's success rate (issue 8's target: ratio <= 3 at equal success).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <ctime>
#include <thread>

#include <Eigen/Core>

#include "innik/data/dataset.hpp"
#include "innik/solve/newton.hpp"
#include "innik/solve/solver.hpp"

namespace {

// CPU time of the calling thread: robust to other load on a shared machine,
// where wall time is not (these loops are single-threaded).
double thread_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

struct Fixture {
  std::shared_ptr<const innik::IkModel> model;
  innik::RowMatrixXd poses;
  static const Fixture& get() {
    static const Fixture f = [] {
      Eigen::setNbThreads(1);
      Fixture x;
      const char* path = std::getenv("INNIK_BENCH_MODEL");
      x.model = std::make_shared<innik::IkModel>(innik::load_model(
          path ? std::string(path)
               : std::string(INNIK_SOURCE_DIR) + "/models/planar4-expost-w32.innik"));
      innik::DatasetOptions d;
      d.samples = 21000;
      d.validation = 10000;
      d.test = 1000;
      d.seed = 12345;  // poses the model never saw
      x.poses = innik::generate_dataset(*x.model->shared_robot(), x.model->prior(), d).test.pose;
      return x;
    }();
    return f;
  }
  Eigen::VectorXd pose(Eigen::Index i) const { return poses.row(i % poses.rows()).transpose(); }
};

// Times solver.solve(pose, k), cycling through the fixture's poses.
template <typename Solver>
void time_solves(benchmark::State& state, const Solver& solver) {
  const Fixture& f = Fixture::get();
  const int k = static_cast<int>(state.range(0));
  Eigen::Index i = 0;
  for (auto _ : state) {
    auto s = solver.solve(f.pose(i++), k);
    benchmark::DoNotOptimize(s.solutions.data());
  }
  state.SetItemsProcessed(state.iterations() * k);
}

void BM_SolveInnRefined(benchmark::State& state) {
  time_solves(state, innik::IkSolver(Fixture::get().model));
}

// The hot path: one Solutions and one SolveWorkspace reused (no allocation).
void BM_SolveInnRefinedReused(benchmark::State& state) {
  const Fixture& f = Fixture::get();
  const innik::IkSolver solver(f.model);
  const int k = static_cast<int>(state.range(0));
  innik::Solutions out;
  innik::SolveWorkspace ws;
  Eigen::VectorXd pose(2);
  Eigen::Index i = 0;
  for (auto _ : state) {
    pose = f.poses.row(i++ % f.poses.rows()).transpose();
    solver.solve(pose, k, out, ws);
    benchmark::DoNotOptimize(out.solutions.data());
  }
  state.SetItemsProcessed(state.iterations() * k);
}

void BM_SolveInnSeedsOnly(benchmark::State& state) {
  innik::SolveOptions o;
  o.refine_seeds = false;
  time_solves(state, innik::IkSolver(Fixture::get().model, o));
}

void BM_SolveNewtonRaphson(benchmark::State& state) {
  const Fixture& f = Fixture::get();
  time_solves(state, innik::NewtonRaphsonSolver(f.model->shared_robot(), f.model->prior()));
}

// CPU seconds per solution and the success rate of `solve` over `poses` poses.
template <typename F>
std::pair<double, double> per_solution(F&& solve, int k, int poses) {
  const Fixture& f = Fixture::get();
  solve(f.pose(0), k);  // warm
  long converged = 0;
  const double t0 = thread_seconds();
  for (int i = 0; i < poses; ++i) converged += solve(f.pose(i), k);
  const double s = thread_seconds() - t0;
  return {s / (double(poses) * k), double(converged) / (double(poses) * k)};
}

void BM_PerSolutionVsNewton(benchmark::State& state) {
  const Fixture& f = Fixture::get();
  const int k = static_cast<int>(state.range(0));
  const innik::IkSolver inn(f.model);
  const innik::NewtonRaphsonSolver nr(f.model->shared_robot(), f.model->prior());
  innik::Solutions out;
  innik::SolveWorkspace ws;
  auto inn_solve = [&](const Eigen::VectorXd& pose, int kk) {
    inn.solve(pose, kk, out, ws);
    return out.num_converged();
  };
  auto nr_solve = [&](const Eigen::VectorXd& pose, int kk) {
    return nr.solve(pose, kk).num_converged();
  };
  Eigen::Index i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(inn_solve(f.pose(i++), k));
  const int poses = std::max(20, 2000 / k);
  const auto [t_inn, ok_inn] = per_solution(inn_solve, k, poses);
  const auto [t_nr, ok_nr] = per_solution(nr_solve, k, poses);
  state.SetItemsProcessed(state.iterations() * k);
  state.counters["inn_us"] = t_inn * 1e6;
  state.counters["nr_us"] = t_nr * 1e6;
  state.counters["ratio_to_nr"] = t_inn / t_nr;
  state.counters["inn_success"] = ok_inn;
  state.counters["nr_success"] = ok_nr;
  state.counters["hidden"] = f.model->inn().config().hidden;
}

// solve_batch over all 1000 poses, k = 10, on range(0) threads.
void BM_SolveBatch(benchmark::State& state) {
  const Fixture& f = Fixture::get();
  const innik::IkSolver solver(f.model);
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    auto all = solver.solve_batch(f.poses, 10, threads);
    benchmark::DoNotOptimize(all.data());
  }
  state.SetItemsProcessed(state.iterations() * f.poses.rows() * 10);
  state.counters["cores"] = std::thread::hardware_concurrency();
}

BENCHMARK(BM_SolveInnRefined)->Arg(1)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SolveInnRefinedReused)
    ->Arg(1)
    ->Arg(10)
    ->Arg(100)
    ->Arg(1000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SolveInnSeedsOnly)
    ->Arg(1)
    ->Arg(10)
    ->Arg(100)
    ->Arg(1000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SolveNewtonRaphson)
    ->Arg(1)
    ->Arg(10)
    ->Arg(100)
    ->Arg(1000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PerSolutionVsNewton)
    ->Arg(1)
    ->Arg(10)
    ->Arg(100)
    ->Arg(1000)
    ->Unit(benchmark::kMicrosecond);
// Wall time: the point is how much two threads shorten it.
BENCHMARK(BM_SolveBatch)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
