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

void run_bench(const BenchArgs& a) {
  const auto robot = load_robot(a.robot);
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
  cmd->add_flag("--json", a->json, "One JSON row per solver");
  cmd->callback([a] { run_bench(*a); });
}

}  // namespace innik::cli
