#include "eval_bands.hpp"

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "common.hpp"
#include "innik/eval/radius_bands.hpp"

namespace innik::cli {
namespace {

nlohmann::json report_json(const RadiusBandReport& r) {
  nlohmann::json bands = nlohmann::json::array();
  for (const auto& b : r.bands) {
    bands.push_back({{"lower", b.lower},
                     {"upper", std::isfinite(b.upper) ? nlohmann::json(b.upper) : nlohmann::json()},
                     {"targets", b.targets},
                     {"rmse", b.stats.rmse},
                     {"median", b.stats.median}});
  }
  return {{"rmse", r.overall.rmse},
          {"median", r.overall.median},
          {"p95", r.overall.p95},
          {"bands", bands}};
}

void print_row(const char* name, const RadiusBandReport& r) {
  std::printf("%-22s %8.4f %8.4f", name, r.overall.rmse, r.overall.median);
  for (const auto& b : r.bands) {
    if (b.targets > 0) {
      std::printf(" %8.4f (%6lld)", b.stats.rmse, static_cast<long long>(b.targets));
    } else {
      std::printf(" %8s (%6d)", "-", 0);
    }
  }
  std::printf("\n");
}

}  // namespace

void print_radius_bands(const std::shared_ptr<const IkModel>& model, const Dataset& test,
                        const RowMatrixXd& support, const BandArgs& a) {
  SolveOptions o;
  o.refine_seeds = false;
  o.seed = a.seed;
  o.temperature = a.temperature;
  const IkSolver solver(model, o);
  const Eigen::Index P = a.poses > 0 ? std::min<Eigen::Index>(a.poses, test.size()) : test.size();
  const RadiusBandReport paper =
      radius_band_errors(solver, test.pose.topRows(P), a.samples_per_pose);
  const RowMatrixXd uniform = uniform_workspace_targets(model->robot(), a.uniform_targets, a.seed,
                                                        &support, a.support_min_count);
  const RadiusBandReport even = radius_band_errors(solver, uniform, a.samples_per_pose);
  if (a.json) {
    print_result_json(nlohmann::json{{"method", model->method()},
                                     {"temperature", a.temperature},
                                     {"samples_per_pose", a.samples_per_pose},
                                     {"paper_protocol", report_json(paper)},
                                     {"uniform_workspace", report_json(even)}});
    return;
  }
  std::printf(
      "model        %s, %d DOF, temperature %g, %d unrefined samples per target; uniform "
      "targets where a 64x64 grid cell holds >= %lld training poses\n",
      model->method().c_str(), model->dof(), a.temperature, a.samples_per_pose,
      static_cast<long long>(a.support_min_count));
  std::printf("%-22s %8s %8s %17s %17s %17s\n", "targets", "RMSE", "median", "|x|<1 (targets)",
              "1-2", ">2");
  print_row(("paper test split (" + std::to_string(P) + ")").c_str(), paper);
  print_row(("uniform workspace (" + std::to_string(a.uniform_targets) + ")").c_str(), even);
}

}  // namespace innik::cli
