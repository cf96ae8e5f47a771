#include "compare_robot.hpp"

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "innik/eval/bench_ik.hpp"
#include "innik/model/model.hpp"
#include "innik/solve/model_free.hpp"
#include "innik/solve/model_seeded_ik.hpp"
#include "lookup_option.hpp"

namespace innik::cli {
namespace {

// What a learned seeder holds: its float weights (lookup's figure is its
// table and k-d tree).
std::size_t model_bytes(const IkModel& model) {
  const auto params =
      model.conditional() ? model.conditional()->num_params() : model.inn().num_params();
  return static_cast<std::size_t>(params) * sizeof(float);
}

}  // namespace

void run_compare_robot(const CompareRobotArgs& a) {
  const auto robot = load_robot(a.robot);
  if (a.targets < 1) throw std::invalid_argument("--poses: must be >= 1");
  if (a.k < 1) throw std::invalid_argument("-k: must be >= 1");
  if (!(a.time_cap_ms > 0)) throw std::invalid_argument("--time-cap-ms: must be > 0");
  std::vector<std::unique_ptr<LocalIk>> locals;
  std::stringstream names(a.solvers);
  std::string name;
  while (std::getline(names, name, ',')) {
    try {
      locals.push_back(
          make_model_free_ik(name, robot, a.tolerance, a.time_cap_ms * 1e-3, a.lookup));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--solvers: ") + e.what());
    }
  }
  std::shared_ptr<const IkModel> model;
  if (!a.model.empty()) {
    model = std::make_shared<const IkModel>(load_model(a.model, robot));
    ModelSeedOptions o;
    o.starts_per_k = a.lookup.starts_per_k;  // as many starts as lookup's
    o.temperature = a.temperature;
    o.seed = a.seed;
    locals.push_back(make_model_seeded_ik(model, a.tolerance, o));
  }
  const auto targets = bench_ik_targets(*robot, a.targets, a.seed);
  std::vector<DistinctRow> rows;
  for (const auto& local : locals) {
    rows.push_back(
        distinct_row(*local, local->name(), targets, a.k, a.time_cap_ms * 1e-3, a.tolerance));
  }
  if (a.json) {
    nlohmann::json j = nlohmann::json::array();
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const DistinctRow& r = rows[i];
      j.push_back({{"solver", r.solver},
                   {"success", r.success},
                   {"all_k", r.all_k},
                   {"mean_found", r.mean_found},
                   {"k", r.k},
                   {"median_ms", r.median_ms},
                   {"p99_ms", r.p99_ms},
                   {"mean_ms", r.mean_ms},
                   {"max_position_error", r.max_position_error},
                   {"max_rotation_error", r.max_rotation_error},
                   {"diversity", r.diversity}});
      if (const PoseTable* t = lookup_table(*locals[i])) {
        j.back()["table_rows"] = t->size();
        j.back()["memory_bytes"] = t->memory_bytes();
      }
      if (model && i + 1 == locals.size()) j.back()["memory_bytes"] = model_bytes(*model);
    }
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf(
      "%s: %d targets (uniform within limits, seed %llu), k = %d, cap %.3g ms, "
      "tolerance %.0e\n",
      a.robot.urdf.c_str(), a.targets, static_cast<unsigned long long>(a.seed), a.k, a.time_cap_ms,
      a.tolerance);
  std::printf("%-17s %8s %8s %9s %9s %9s %11s %11s %9s\n", "solver", "success", "all k", "found/k",
              "median ms", "p99 ms", "max pos m", "max rot rad", "diversity");
  for (const DistinctRow& r : rows) {
    std::printf("%-17s %7.1f%% %7.1f%% %6.2f/%-2d %9.4f %9.4f %11.2e %11.2e %9.3f\n",
                r.solver.c_str(), 100 * r.success, 100 * r.all_k, r.mean_found, r.k, r.median_ms,
                r.p99_ms, r.max_position_error, r.max_rotation_error, r.diversity);
  }
  for (const auto& local : locals) {
    const std::string line = lookup_memory_line(*local);
    if (!line.empty()) std::printf("%s\n", line.c_str());
  }
  if (model) {
    std::printf("model: %s, %.2f MB (float weights)\n", a.model.c_str(),
                static_cast<double>(model_bytes(*model)) / 1e6);
  }
}

}  // namespace innik::cli
