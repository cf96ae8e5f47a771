// innik solve: k solutions for one target pose from a model.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "commands.hpp"
#include "common.hpp"
#include "innik/eval/spatial_errors.hpp"
#include "innik/solve/solver.hpp"
#include "lookup_option.hpp"
#include "solution_json.hpp"
#include "solve_robot.hpp"

namespace innik::cli {
namespace {

struct SolveArgs {
  std::string model, pose, backend = "tiny";
  int k = 10;
  std::uint64_t seed = 0;
  double seed_pull = 0, tolerance = 1e-9;
  bool no_refine = false, json = false;
  double temperature = 1.0;
};

void run_solve(const SolveArgs& a, const std::shared_ptr<const IkModel>& model) {
  const std::shared_ptr<const SpatialChain> chain = spatial_chain_of(*model);
  const bool spatial = chain != nullptr;
  const Eigen::VectorXd pose =
      spatial ? parse_spatial_pose(a.pose, *chain) : parse_pose(a.pose, model->pose_dim());
  SolveOptions o;
  o.refine_seeds = !a.no_refine;
  o.refine.backend = refine_backend_from_name(a.backend);
  o.refine.seed_pull = a.seed_pull;
  o.refine.tolerance = a.tolerance;
  o.seed = a.seed;
  o.temperature = a.temperature;
  const IkSolver solver(model, o);
  const Solutions s = solver.solve(pose, a.k);
  for (const Solution& x : s.solutions) {
    // A non-finite result is an error, never a solution (nor "null").
    if (!x.joints.allFinite() || !x.seed.allFinite() || !std::isfinite(x.error) ||
        !std::isfinite(x.seed_error)) {
      throw std::runtime_error("solve: the model gave non-finite joints for --pose " + a.pose +
                               "; no solution");
    }
  }
  if (a.json) {
    nlohmann::json rows = nlohmann::json::array();
    for (const Solution& x : s.solutions) rows.push_back(solution_json(x, model->robot(), pose));
    nlohmann::json j = {{"model", a.model},
                        {"pose", to_json(pose)},
                        {"k", a.k},
                        {"solutions", rows},
                        {"rmse_unrefined", s.rmse_unrefined()},
                        {"rmse_refined", s.rmse_refined()}};
    j.update(solve_summary_json(s));
    print_result_json(j);
    return;
  }
  std::printf("target (%s) with %s, k = %d\n", a.pose.c_str(), a.model.c_str(), a.k);
  std::printf("%3s  %-40s %10s  %-40s %10s %4s %s\n", "#", "INN seed (rad)", "seed err",
              "refined (rad)", "error", "its", "ok");
  for (int i = 0; i < s.size(); ++i) {
    const Solution& x = s.solutions[i];
    std::string seed, joints;
    char buf[32];
    for (int j = 0; j < x.seed.size(); ++j) {
      std::snprintf(buf, sizeof buf, "%s%.3f", j ? " " : "", x.seed[j]);
      seed += buf;
      std::snprintf(buf, sizeof buf, "%s%.3f", j ? " " : "", x.joints[j]);
      joints += buf;
    }
    std::printf("%3d  %-40s %10.2e  %-40s %10.2e %4d %s\n", i + 1, seed.c_str(), x.seed_error,
                joints.c_str(), x.error, x.iterations, x.converged ? "yes" : "no");
  }
  std::printf("converged %d/%d; RMSE unrefined %.4g (the paper's figure), refined %.3g; %.0f us\n",
              s.num_converged(), s.size(), s.rmse_unrefined(), s.rmse_refined(), 1e6 * s.seconds);
}

}  // namespace

void add_solve_command(CLI::App& app) {
  auto a = std::make_shared<SolveArgs>();
  auto r = std::make_shared<SolveRobotArgs>();
  CLI::App* cmd = app.add_subcommand(
      "solve", "Solve IK for one target: k INN seeds, refined (--model), or model-free (--robot)");
  auto* model = cmd->add_option("--model", a->model, "Model file");
  // Model-free on a URDF arm (solve_robot.cpp).
  add_robot_options(cmd, &r->robot, false);
  auto* solver = cmd->add_option(
      "--solver", r->solver, "With --robot: bounded-lm, newton, slsqp, kdl-nr-jl, kdl-lma, lookup");
  auto* cap = cmd->add_option("--time-cap-ms", r->time_cap_ms,
                              "With --robot: time for the k solutions (ms)");
  auto* near = cmd->add_option("--near", r->near,
                               "With --robot: the current configuration q1,...,qn; solutions "
                               "nearest to it first (the first start is it)");
  model->excludes(solver)->excludes(cap)->excludes(near);
  for (CLI::Option* o : add_lookup_options(cmd, &r->lookup)) model->excludes(o);
  cmd->add_option("--pose", a->pose, "Target pose, comma-separated (x,y for a planar arm)")
      ->required();
  cmd->add_option("-k", a->k, "Number of solutions")->check(CLI::Range(1, kMaxSolutions));
  cmd->add_option("--seed", a->seed, "Seed of the latent draws")->check(CLI::NonNegativeNumber);
  auto* backend = cmd->add_option("--backend", a->backend,
                                  "Refinement: tiny (ceres::TinySolver), ceres, bounded (with "
                                  "--robot: bounded-lm and lookup only)");
  auto* pull = cmd->add_option("--seed-pull", a->seed_pull,
                               "Weight of a pull towards each seed (diversity)");
  cmd->add_option("--tolerance", a->tolerance, "Converged when the error is below this");
  // Refinement settings without refinement are a mistake, not a no-op.
  cmd->add_flag("--no-refine", a->no_refine,
                "The INN's seeds only (with --robot: --solver lookup's table rows)")
      ->excludes(backend)
      ->excludes(pull);
  cmd->add_option("--temperature", a->temperature,
                  "Conditional models: latents z ~ N(0, t^2 I) (default 1)");
  cmd->add_flag("--json", a->json, "Print JSON");
  cmd->callback([a, r, cmd] {
    const bool has_robot = !r->robot.urdf.empty();
    if (!has_robot && a->model.empty()) {
      throw std::invalid_argument("solve: give --model, --robot, or both (a spatial model)");
    }
    if (!a->model.empty()) {
      // Its file carries its robot; --robot, if given, must be that one.
      const std::shared_ptr<const IkModel> model = load_model_option(a->model, r->robot);
      if (spatial_chain_of(*model)) {
        // A spatial model: its limits bound the refinement, and success is
        // 1e-6 m and rad unless --tolerance says otherwise.
        if (!cmd->count("--backend")) a->backend = "bounded";
        if (!cmd->count("--tolerance")) a->tolerance = 1e-6;
      }
      return run_solve(*a, model);
    }
    r->pose = a->pose;
    r->k = a->k;
    r->seed = a->seed;
    r->json = a->json;
    // The planar default (1e-9) is for a model's arm; a URDF arm's success
    // is 1e-6 m and rad unless --tolerance says otherwise.
    r->tolerance = cmd->count("--tolerance") ? a->tolerance : 1e-6;
    // Refinement settings: honoured where they mean something
    // (solve_robot.cpp), refused elsewhere.
    if (cmd->count("--backend")) r->backend = a->backend;
    r->seed_pull_given = cmd->count("--seed-pull") > 0;
    r->seed_pull = a->seed_pull;
    r->no_refine = a->no_refine;
    run_solve_robot(*r);
  });
}

}  // namespace innik::cli
