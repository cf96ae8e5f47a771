// innik bench-ik: TRAC-IK's IK benchmark protocol on a URDF arm (random
// configurations within the limits → FK → targets; every solver seeded from
// the mid-limit configuration; timeout; full pose at the tolerance; solve
// rate and mean time with failures counted), our solvers and KDL's measured
// here, printed beside TRAC-IK's published figures.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "common.hpp"
#include "innik/eval/bench_ik.hpp"
#include "innik/eval/near_bench.hpp"
#include "innik/solve/model_free.hpp"
#include "lookup_option.hpp"
#include "robot_option.hpp"

namespace innik::cli {
namespace {

struct BenchArgs {
  RobotArgs robot;
  int targets = 10000;
  double timeout_ms = 5, tolerance = 1e-5;
  std::uint64_t seed = 0;
  std::string solvers = "bounded-lm,newton,slsqp,kdl-nr-jl,kdl-lma";
  PoseTableOptions lookup;
  bool json = false;
  // --near MOVE: the solve_near protocol instead (near_bench.hpp).
  double near_move = 0;
};

// TRAC-IK's README (its machine, 5 ms, 1e-5, 10 000 samples), by URDF name.
struct Published {
  const char* robot;
  const char* solver;
  double success, mean_ms;
};
constexpr Published kPublished[] = {
    {"panda", "TRAC-IK (published)", 0.9970, 0.38},
    {"panda", "KDL (published)", 0.6177, 2.14},
    {"iiwa", "TRAC-IK (published, iiwa 14)", 0.9984, 0.31},
};

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(item);
  return out;
}

// --near: solve_near(pose, q) with the front door's defaults (bounded LM,
// 25 iterations per start, 1e-6), one call at a time on one thread.
void run_near_bench(const BenchArgs& a, const std::shared_ptr<const SpatialChain>& robot) {
  NearBenchOptions o;
  o.targets = a.targets;
  o.max_move = a.near_move;
  o.seed = a.seed;
  SolverOptions so;
  so.time_cap = a.timeout_ms * 1e-3;
  const NearBenchRow r = near_bench(Solver(robot, so), o);
  if (a.json) {
    const nlohmann::json j = {{"targets", r.targets}, {"max_move", o.max_move},
                              {"within", o.within},   {"converged", r.converged},
                              {"near", r.near},       {"share_near", r.share_near},
                              {"mean_ms", r.mean_ms}, {"median_ms", r.median_ms},
                              {"p99_ms", r.p99_ms},   {"max_distance", r.max_distance}};
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf(
      "%s: solve_near on %d targets, each a configuration q moved by <= %.3g per joint; "
      "seed %llu, cap %.3g ms\n",
      a.robot.urdf.c_str(), r.targets, o.max_move, static_cast<unsigned long long>(o.seed),
      a.timeout_ms);
  std::printf(
      "first solution within %.3g of q (largest joint difference): %.2f%% (%d); "
      "converged %d; largest difference %.3g\n",
      o.within, 100 * r.share_near, r.near, r.converged, r.max_distance);
  std::printf("per call: mean %.4f ms, median %.4f ms, p99 %.4f ms (one thread)\n", r.mean_ms,
              r.median_ms, r.p99_ms);
}

void run_bench(const BenchArgs& a) {
  const auto robot = load_robot(a.robot);
  if (a.near_move > 0) return run_near_bench(a, robot);
  BenchIkOptions o;
  o.targets = a.targets;
  o.timeout = a.timeout_ms * 1e-3;
  o.tolerance = a.tolerance;
  o.seed = a.seed;
  std::string why;
  if (!o.is_valid(&why)) throw std::invalid_argument("--" + why);
  // Every solver is built before the first is measured: a bad name fails
  // at once.
  std::vector<std::unique_ptr<LocalIk>> locals;
  for (const std::string& name : split(a.solvers)) {
    try {
      locals.push_back(make_model_free_ik(name, robot, o.tolerance, o.timeout, a.lookup));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--solvers: ") + e.what());
    }
  }
  const auto targets = bench_ik_targets(*robot, o.targets, o.seed);
  std::vector<BenchIkRow> rows;
  for (const auto& local : locals) {
    // KDL's NR_JL loops to the timeout itself (TRAC-IK's harness); the
    // others restart from random configurations until it.
    const bool restarts = local->name() != "kdl-nr-jl";
    const std::string name = local->name() + (restarts ? "+restarts" : "");
    rows.push_back(bench_ik_row(*local, name, targets, o, restarts));
  }
  const std::string stem = std::filesystem::path(a.robot.urdf).stem().string();
  if (a.json) {
    nlohmann::json j = nlohmann::json::array();
    for (const BenchIkRow& r : rows) {
      j.push_back({{"solver", r.solver},
                   {"success", r.success},
                   {"mean_ms", r.mean_ms},
                   {"median_ms", r.median_ms},
                   {"p99_ms", r.p99_ms},
                   {"solved", r.solved},
                   {"targets", r.targets},
                   {"max_position_error", r.max_position_error},
                   {"max_rotation_error", r.max_rotation_error},
                   {"measured", true}});
    }
    for (const Published& p : kPublished) {
      if (stem.find(p.robot) == std::string::npos) continue;
      j.push_back({{"solver", p.solver},
                   {"success", p.success},
                   {"mean_ms", p.mean_ms},
                   {"measured", false}});
    }
    print_result_json(j);
    return;
  }
  std::printf(
      "%s (%s): %d targets, seed %llu, timeout %.3g ms, tolerance %.0e (||e||, m and rad)\n",
      a.robot.urdf.c_str(), robot->id().c_str(), o.targets, static_cast<unsigned long long>(o.seed),
      a.timeout_ms, o.tolerance);
  std::printf("%-30s %9s %9s %9s %9s %11s %11s\n", "solver", "success", "mean ms", "median",
              "p99 ms", "max pos m", "max rot rad");
  for (const BenchIkRow& r : rows) {
    std::printf("%-30s %8.2f%% %9.4f %9.4f %9.4f %11.2e %11.2e\n", r.solver.c_str(),
                100 * r.success, r.mean_ms, r.median_ms, r.p99_ms, r.max_position_error,
                r.max_rotation_error);
  }
  for (const Published& p : kPublished) {
    if (stem.find(p.robot) == std::string::npos) continue;
    std::printf("%-30s %8.2f%% %9.2f %9s %9s   (their machine)\n", p.solver, 100 * p.success,
                p.mean_ms, "-", "-");
  }
  for (const auto& local : locals) {
    const std::string line = lookup_memory_line(*local);
    if (!line.empty()) std::printf("%s\n", line.c_str());
  }
}

}  // namespace

void add_bench_ik_command(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand("bench-ik", "TRAC-IK's IK benchmark protocol on a URDF arm");
  add_robot_options(cmd, &a->robot, true);
  cmd->add_option("--targets", a->targets, "Random target poses")->check(CLI::PositiveNumber);
  cmd->add_option("--timeout-ms", a->timeout_ms, "Time per solve (ms)")->check(CLI::PositiveNumber);
  cmd->add_option("--tolerance", a->tolerance, "Success: ||pose error|| <= this (m, rad)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", a->seed, "Seed of the target configurations");
  cmd->add_option("--solvers", a->solvers,
                  "Comma-separated: bounded-lm, newton, slsqp, kdl-nr-jl, kdl-lma, lookup");
  add_lookup_options(cmd, &a->lookup);
  auto* near = cmd->add_option("--near", a->near_move,
                               "The solve_near protocol: targets move a configuration by at most "
                               "this per joint (rad; TRAC-IK's benchmark otherwise)")
                   ->check(CLI::PositiveNumber);
  near->excludes(cmd->get_option("--solvers"))->excludes(cmd->get_option("--tolerance"));
  cmd->add_flag("--json", a->json, "One JSON row per solver");
  cmd->callback([a] { run_bench(*a); });
}

}  // namespace innik::cli
