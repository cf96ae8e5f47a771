#include "eval_spatial.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "innik/eval/seed_samples.hpp"
#include "innik/eval/spatial_errors.hpp"

namespace innik::cli {
namespace {

constexpr double kDegrees = 180.0 / M_PI;

nlohmann::json summary_json(const ErrorSummary& s, double scale) {
  if (s.mean < 0) return nullptr;
  return {{"mean", s.mean * scale}, {"median", s.median * scale}, {"p95", s.p95 * scale}};
}

}  // namespace

void print_spatial_eval(const std::shared_ptr<const IkModel>& model, const Dataset& test,
                        const SpatialEvalArgs& a) {
  SolveOptions o;
  o.seed = a.seed;
  o.temperature = a.temperature;
  // Spatial success (docs/spatial.md): 1e-6 m and rad with every joint
  // within its limits, which the bounded LM keeps.
  o.refine.backend = RefineBackend::kBoundedLM;
  o.refine.tolerance = 1e-6;
  const IkSolver solver(model, o);
  const Eigen::Index P = a.poses > 0 ? std::min<Eigen::Index>(a.poses, test.size()) : test.size();
  const RowMatrixXd poses = test.pose.topRows(P);
  // One refined solve per pose: its solutions keep their unrefined seeds,
  // which are what the seed errors measure.
  const int k = a.samples_per_pose;
  RowMatrixXd seed_rows(P * k, model->dof());
  std::int64_t converged = 0, total = 0;
  double seconds = 0;
  for (Eigen::Index i = 0; i < P; ++i) {
    const Solutions s = solver.solve(poses.row(i).transpose(), k);
    for (int j = 0; j < k; ++j) seed_rows.row(i * k + j) = s.solutions[j].seed.transpose();
    converged += s.num_converged();
    total += static_cast<std::int64_t>(s.solutions.size());
    seconds += s.seconds;
  }
  const JointPrior* limits = model->prior().has_limits() ? &model->prior() : nullptr;
  const SpatialErrorStats seeds =
      spatial_error_stats(model->robot(), seed_rows, repeat_rows(poses, k), limits);
  const double success = total ? double(converged) / double(total) : 0.0;
  const double ms_per_solution = total ? 1e3 * seconds / double(total) : 0.0;
  if (a.json) {
    std::cout << nlohmann::json{{"method", model->method()},
                                {"robot", model->robot().id()},
                                {"temperature", a.temperature},
                                {"test_poses", P},
                                {"samples_per_pose", a.samples_per_pose},
                                {"unrefined_position_mm", summary_json(seeds.position, 1e3)},
                                {"unrefined_rotation_deg", summary_json(seeds.rotation, kDegrees)},
                                {"unrefined_within_limits", seeds.within_limits},
                                {"refined_success", success},
                                {"refined_ms_per_solution", ms_per_solution}}
                     .dump(2)
              << "\n";
    return;
  }
  std::printf("model        %s on %s, temperature %g\n", model->method().c_str(),
              model->robot().id().c_str(), a.temperature);
  std::printf("protocol     %lld test poses x %d seeds; errors of the unrefined seeds\n",
              static_cast<long long>(P), a.samples_per_pose);
  std::printf("%-22s %9s %9s %9s\n", "unrefined", "mean", "median", "p95");
  std::printf("%-22s %9.2f %9.2f %9.2f\n", "position (mm)", 1e3 * seeds.position.mean,
              1e3 * seeds.position.median, 1e3 * seeds.position.p95);
  if (seeds.rotation.mean >= 0) {
    std::printf("%-22s %9.2f %9.2f %9.2f\n", "rotation (deg)", kDegrees * seeds.rotation.mean,
                kDegrees * seeds.rotation.median, kDegrees * seeds.rotation.p95);
  }
  std::printf("within limits          %.1f %% of the seeds\n", 100.0 * seeds.within_limits);
  std::printf("refined                %.2f %% converged within limits, %.3f ms per solution\n",
              100.0 * success, ms_per_solution);
}

}  // namespace innik::cli
