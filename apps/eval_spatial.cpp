#include "eval_spatial.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <vector>
#include <nlohmann/json.hpp>

#include "common.hpp"
#include "innik/eval/restart_reference.hpp"
#include "innik/eval/seed_samples.hpp"
#include "innik/eval/spatial_errors.hpp"

namespace innik::cli {
namespace {

constexpr double kDegrees = 180.0 / M_PI;

nlohmann::json summary_json(const ErrorSummary& s, double scale) {
  if (s.mean < 0) return nullptr;
  return {{"mean", s.mean * scale}, {"median", s.median * scale}, {"p95", s.p95 * scale}};
}

// Posterior MMD of the unrefined seeds and the refined solutions (k per
// pose) against each pose's restart reference, with the floor: a second
// restart sample of k scored the same way.
struct SpatialMmd {
  RestartMmd seeds, refined, floor;
  std::int64_t poses = 0;
  double mean_reference = 0;  // solutions per reference set
};

SpatialMmd spatial_mmd(const IkModel& model, const RowMatrixXd& poses, const RowMatrixXd& seeds,
                       const RowMatrixXd& refined, int k, const SpatialEvalArgs& a) {
  SpatialMmd out;
  out.poses = std::min<Eigen::Index>(a.mmd_poses, poses.rows());
  if (out.poses == 0) return out;
  RestartReferenceOptions o;
  o.solutions = a.reference_solutions;
  o.seed = a.seed;
  std::vector<PosteriorTarget> refs;
  RowMatrixXd floor(out.poses * k, model.dof());
  floor.setConstant(std::numeric_limits<double>::quiet_NaN());
  for (Eigen::Index i = 0; i < out.poses; ++i) {
    const Eigen::VectorXd target = poses.row(i).transpose();
    const RowMatrixXd ref = restart_reference(model.shared_robot(), target, o, 0);
    out.mean_reference += double(ref.rows()) / double(out.poses);
    refs.emplace_back(ref);
    RestartReferenceOptions fo = o;
    fo.solutions = std::max(k, kMinReferenceSamples);
    const RowMatrixXd other = restart_reference(model.shared_robot(), target, fo, 1);
    for (Eigen::Index j = 0; j < std::min<Eigen::Index>(k, other.rows()); ++j) {
      floor.row(i * k + j) = other.row(j);
    }
  }
  out.seeds = restart_mmd(refs, seeds.topRows(out.poses * k));
  out.refined = restart_mmd(refs, refined.topRows(out.poses * k));
  out.floor = restart_mmd(refs, floor);
  return out;
}

nlohmann::json mmd_json(const RestartMmd& m) {
  if (m.targets == 0) return nullptr;
  return {{"mmd", m.mmd}, {"targets", m.targets}};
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
  RowMatrixXd seed_rows(P * k, model->dof()), refined_rows(P * k, model->dof());
  std::int64_t converged = 0, total = 0;
  double seconds = 0;
  for (Eigen::Index i = 0; i < P; ++i) {
    const Solutions s = solver.solve(poses.row(i).transpose(), k);
    for (int j = 0; j < k; ++j) {
      seed_rows.row(i * k + j) = s.solutions[j].seed.transpose();
      refined_rows.row(i * k + j) = s.solutions[j].joints.transpose();
    }
    converged += s.num_converged();
    total += static_cast<std::int64_t>(s.solutions.size());
    seconds += s.seconds;
  }
  const JointPrior* limits = model->prior().has_limits() ? &model->prior() : nullptr;
  const SpatialErrorStats seeds =
      spatial_error_stats(model->robot(), seed_rows, repeat_rows(poses, k), limits);
  const double success = total ? double(converged) / double(total) : 0.0;
  const double ms_per_solution = total ? 1e3 * seconds / double(total) : 0.0;
  const SpatialMmd mmd = spatial_mmd(*model, poses, seed_rows, refined_rows, k, a);
  if (a.json) {
    print_result_json(
        nlohmann::json{{"method", model->method()},
                       {"robot", model->robot().id()},
                       {"temperature", a.temperature},
                       {"test_poses", P},
                       {"samples_per_pose", a.samples_per_pose},
                       {"unrefined_position_mm", summary_json(seeds.position, 1e3)},
                       {"unrefined_rotation_deg", summary_json(seeds.rotation, kDegrees)},
                       {"unrefined_within_limits", seeds.within_limits},
                       {"refined_success", success},
                       {"refined_ms_per_solution", ms_per_solution},
                       {"posterior_mmd",
                        {{"poses", mmd.poses},
                         {"reference_solutions", a.reference_solutions},
                         {"mean_reference_size", mmd.mean_reference},
                         {"unrefined", mmd_json(mmd.seeds)},
                         {"refined", mmd_json(mmd.refined)},
                         {"restart_floor", mmd_json(mmd.floor)}}}});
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
  if (mmd.poses == 0) return;
  std::printf("posterior MMD          against %lld restart references (%.0f solutions each, "
              "docs/spatial.md)\n",
              static_cast<long long>(mmd.poses), mmd.mean_reference);
  std::printf("  unrefined %.4f   refined %.4f   restart floor %.4f (k = %d)\n", mmd.seeds.mmd,
              mmd.refined.mmd, mmd.floor.mmd, k);
}

}  // namespace innik::cli
