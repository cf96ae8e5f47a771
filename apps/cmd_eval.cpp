// innik eval: the paper's evaluation protocol on a model's test split.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "commands.hpp"
#include "common.hpp"
#include "density_option.hpp"
#include "eval_bands.hpp"
#include "eval_spatial.hpp"
#include "innik/eval/metrics.hpp"
#include "innik/train/expost.hpp"
#include "memory.hpp"
#include "robot_option.hpp"

namespace innik::cli {
namespace {

struct EvalArgs {
  std::string model;
  int samples_per_pose = 10;
  std::int64_t poses = 0;
  std::uint64_t seed = 0;
  std::string refit;
  bool json = false;
  bool bands = false;
  std::int64_t uniform_targets = 10000;
  std::int64_t support_min_count = 1;
  double temperature = 1.0;
  RobotArgs robot;  // a spatial model's URDF: optional, its file carries it
  std::int64_t mmd_poses = 20;
  int reference_solutions = 200;
};

nlohmann::json stats_json(const IkErrorStats& s) {
  return {{"rmse", s.rmse},
          {"rmse_coordinate", s.rmse_coordinate},
          {"rmse_per_coordinate", to_json(s.rmse_per_coordinate)},
          {"median", s.median},
          {"p95", s.p95},
          {"max", s.max},
          {"count", s.count}};
}

// The report as JSON; rmse_expost < 0: not measured.
void print_eval_json(const EvalArgs& a, const IkModel& model, const EvalReport& r,
                     double rmse_expost) {
  nlohmann::json j = {
      {"model", a.model},
      {"dof", model.dof()},
      {"method", model.method()},
      {"density", r.density},
      {"test_poses", r.test_poses},
      {"samples_per_pose", r.samples_per_pose},
      {"rmse_definition",
       "Euclidean: sqrt(mean ||fk(theta_hat) - x||^2); "
       "rmse_coordinate = rmse / sqrt(pose_dim)"},
      {"rmse", r.own_density.rmse},
      {"rmse_coordinate", r.own_density.rmse_coordinate},
      {"rmse_per_coordinate", to_json(r.own_density.rmse_per_coordinate)},
      {"median", r.own_density.median},
      {"p95", r.own_density.p95},
      {"rmse_standard_normal", r.standard_normal.rmse},
      {"rmse_oracle_z", r.oracle_z.rmse},
      {"own_density", stats_json(r.own_density)},
      {"standard_normal", stats_json(r.standard_normal)},
      {"oracle_z", stats_json(r.oracle_z)},
      {"forward_rmse", r.forward_rmse},
      {"rmse_expost_gaussian", rmse_expost >= 0 ? nlohmann::json(rmse_expost) : nlohmann::json()},
      {"latent_mean", to_json(r.latent_mean)},
      {"latent_std", to_json(r.latent_std)},
  };
  print_result_json(j);
}

void run_eval(const EvalArgs& a) {
  const std::shared_ptr<const IkModel> shared = load_model_option(a.model, a.robot);
  const IkModel& loaded = *shared;
  if (!a.refit.empty()) require_expost(loaded, "--refit", "it replaces an ex-post density");
  const DatasetOptions d = dataset_options_of(loaded);
  const std::int64_t poses = a.poses > 0 ? std::min(a.poses, d.test) : d.test;
  // Targets, latents, joints and errors of every (pose, sample) row at once.
  check_memory("--samples-per-pose " + std::to_string(a.samples_per_pose) + " x " +
                   std::to_string(poses) + " test poses",
               double(poses) * a.samples_per_pose * (2.0 * loaded.dof() + 2) * sizeof(double));
  const DataSplits data = dataset_of(loaded);
  if (spatial_chain_of(loaded)) {
    if (a.bands) throw std::invalid_argument("--bands: planar arms only");
    if (!a.refit.empty()) throw std::invalid_argument("--refit-density: planar arms only");
    print_spatial_eval(shared, data.test,
                       {a.samples_per_pose, a.poses, a.temperature, a.seed, a.json, a.mmd_poses,
                        a.reference_solutions});
    return;
  }
  if (loaded.conditional() || a.bands) {
    // Conditional models have no ex-post density: seeds through IkSolver.
    BandArgs b{a.samples_per_pose,
               a.poses,
               a.uniform_targets,
               a.support_min_count,
               a.temperature,
               a.seed,
               a.json};
    print_radius_bands(shared, data.test, data.train.pose, b);
    return;
  }
  const IkModel model =
      a.refit.empty()
          ? loaded
          : loaded.with_density(fit_expost_density(density_spec_from_cli(a.refit, a.seed),
                                                   loaded.inn(), data.train),
                                loaded.provenance());
  EvalOptions o;
  o.samples_per_pose = a.samples_per_pose;
  o.max_poses = a.poses;
  o.seed = a.seed;
  const EvalReport r = evaluate_model(model, data.test, o);
  for (const IkErrorStats* st : {&r.own_density, &r.standard_normal, &r.oracle_z}) {
    if (!std::isfinite(st->rmse) || !std::isfinite(r.forward_rmse)) {
      throw std::runtime_error("eval: the model gives non-finite joints on its test poses");
    }
  }
  // Models that sample N(0, I) (INN 1) are also scored with a Gaussian fitted
  // ex post to their latents, for comparison with INN 2.
  double rmse_expost = -1;
  if (model.density().kind() == DensityKind::kStandardNormal) {
    const IkModel refit = model.with_density(
        fit_expost_density(DensityKind::kGaussian, model.inn(), data.train), model.provenance());
    rmse_expost = evaluate_model(refit, data.test, o).own_density.rmse;
  }
  if (a.json) return print_eval_json(a, model, r, rmse_expost);
  std::printf("model        %s (%s, %d DOF, density %s)\n", a.model.c_str(), model.method().c_str(),
              model.dof(), r.density.c_str());
  std::printf(
      "protocol     %lld test poses x %d latent samples; RMSE is Euclidean "
      "sqrt(mean |fk(theta) - x|^2), per-coordinate = Euclidean/sqrt(2)\n",
      static_cast<long long>(r.test_poses), r.samples_per_pose);
  std::printf("%-24s %9s %9s %9s %9s\n", "z from", "RMSE", "per-coord", "median", "p95");
  auto row = [](const char* name, const IkErrorStats& s) {
    std::printf("%-24s %9.4f %9.4f %9.4f %9.4f\n", name, s.rmse, s.rmse_coordinate, s.median,
                s.p95);
  };
  row(("model density (" + r.density + ")").c_str(), r.own_density);
  row("standard normal N(0, I)", r.standard_normal);
  row("oracle z = g_z(theta)", r.oracle_z);
  if (rmse_expost >= 0) {
    std::printf("%-24s %9.4f\n", "ex-post Gaussian (refit)", rmse_expost);
  }
  std::printf("forward fit  RMSE of g_x(theta) vs f(theta): %.4f\n", r.forward_rmse);
  std::printf("latents      std of g_z(theta_test):");
  for (int i = 0; i < r.latent_std.size(); ++i) std::printf(" %.4g", r.latent_std[i]);
  std::printf("\n");
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "Evaluate a model with the paper's protocol (unrefined RMSE on the test split)");
  cmd->add_option("--model", a->model, "Model file")->required();
  cmd->add_option("--samples-per-pose", a->samples_per_pose,
                  "Latent samples per test pose (paper: 10)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--poses", a->poses, "Evaluate only the first N test poses (0: all)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", a->seed, "Seed of the latent draws")->check(CLI::NonNegativeNumber);
  cmd->add_option("--refit-density", a->refit,
                  "Refit this density on the training latents before evaluating "
                  "(gaussian, conditional-gaussian, gmm[:K], conditional-gmm[:K], "
                  "standard-normal); the file is unchanged");
  cmd->add_flag("--bands", a->bands,
                "Unrefined error per band of |x| (< 1, 1-2, > 2), on the test split and on "
                "targets uniform over the workspace (always so for conditional models)");
  cmd->add_option("--uniform-targets", a->uniform_targets, "--bands: uniform targets")
      ->check(CLI::Range(std::int64_t{1}, std::int64_t{10000000}));
  cmd->add_option("--support-min-count", a->support_min_count,
                  "--bands: uniform targets only where a 64x64 grid cell holds this many "
                  "training poses (default 1)")
      ->check(CLI::Range(std::int64_t{1}, std::int64_t{1} << 40));
  cmd->add_option("--temperature", a->temperature,
                  "Conditional models: latents z ~ N(0, t^2 I) (default 1)");
  add_robot_options(cmd, &a->robot, false);
  cmd->add_option("--mmd-poses", a->mmd_poses,
                  "Spatial models: posterior MMD against a many-restart reference on the first N "
                  "test poses (default 20; 0: skipped)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--reference-solutions", a->reference_solutions,
                  "Spatial models: distinct refined solutions in each reference set (default 200)")
      ->check(CLI::Range(10, 100000));
  cmd->add_flag("--json", a->json, "Print JSON");
  cmd->callback([a] { run_eval(*a); });
}

}  // namespace innik::cli
