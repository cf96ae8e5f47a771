// innik compare: the INN solver against the baselines on the same test poses.
//
// Rows: "inn" (the INN's seeds alone, unrefined), "inn+refine" (IkSolver's
// default), "newton-raphson" (random prior starts + damped least squares)
// and "lookup+refine" (nearest training poses + the same refinement), each
// scored with solution_metrics.hpp.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "compare_robot.hpp"
#include "innik/eval/solution_metrics.hpp"
#include "innik/solve/lookup.hpp"
#include "innik/solve/newton.hpp"
#include "innik/solve/solver.hpp"
#include "lookup_option.hpp"

namespace innik::cli {
namespace {

struct CompareArgs {
  std::string model;
  std::int64_t poses = 1000;
  int k = 10;
  std::uint64_t seed = 0;
  std::int64_t reference_samples = ReferencePosteriorOptions{}.samples;
  double radius = ReferencePosteriorOptions{}.radius;
  bool json = false, csv = false;
  double temperature = 1.0;  // conditional models' latent scale
};

struct Row {
  std::string solver;
  SolutionReport report;
};

// NaN as JSON null (nlohmann does that; keys keep the order written), as "nan" in CSV and the
// table.
std::string csv_number(double v) {
  if (std::isnan(v)) return "nan";
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

nlohmann::ordered_json row_json(const Row& r) {
  const SolutionReport& s = r.report;
  return {{"solver", r.solver},
          {"success", s.success.solution_rate},
          {"success_1e9", s.success_strict.solution_rate},
          {"rmse", s.rmse},
          {"median_us", s.times.per_pose.median_us},
          {"p99_us", s.times.per_pose.p99_us},
          {"diversity", s.diversity.mean_pairwise},
          {"nn_diversity", s.diversity.mean_nearest},
          {"posterior_mmd", s.posterior_mmd}};
}

// The comparison as JSON, with the posterior's protocol and the columns' definitions.
void print_json(const CompareArgs& a, const std::vector<Row>& rows, Eigen::Index poses,
                const ReferencePosteriorOptions& ro, std::int64_t defined) {
  nlohmann::ordered_json j_rows = nlohmann::ordered_json::array();
  for (const Row& r : rows) j_rows.push_back(row_json(r));
  const nlohmann::ordered_json j = {
      {"model", a.model},
      {"poses", poses},
      {"k", a.k},
      {"rows", j_rows},
      {"posterior",
       {{"radius", ro.radius},
        {"reference_samples", ro.samples},
        {"max_per_target", ro.max_per_target},
        {"min_per_target", kMinReferenceSamples},
        {"targets_defined", defined},
        {"estimator", "unbiased"},
        {"kernel", "inverse multiquadric, sum over h^2 of h^2 / (h^2 + |a - b|^2)"},
        {"widths_sq", kPosteriorMmdWidths},
        {"angles", "wrapped to (-pi, pi]"}}},
      {"definitions",
       {{"success", "fraction of solutions with error <= 1e-6 (success_1e9: <= 1e-9)"},
        {"rmse", "sqrt(mean error^2) over all solutions (Euclidean; unrefined for inn)"},
        {"median_us", "median wall time of one solve(pose, k), microseconds"},
        {"diversity", "mean pairwise wrapped joint-space distance of a pose's k solutions"},
        {"nn_diversity", "mean wrapped distance to the nearest other solution"}}}};
  std::cout << j.dump(2) << "\n";
}

void print_csv(const std::vector<Row>& rows) {
  std::cout << "solver,success,success_1e9,rmse,median_us,p99_us,diversity,nn_diversity,"
               "posterior_mmd\n";
  for (const Row& r : rows) {
    const SolutionReport& s = r.report;
    std::cout << r.solver << ',' << csv_number(s.success.solution_rate) << ','
              << csv_number(s.success_strict.solution_rate) << ',' << csv_number(s.rmse) << ','
              << csv_number(s.times.per_pose.median_us) << ','
              << csv_number(s.times.per_pose.p99_us) << ',' << csv_number(s.diversity.mean_pairwise)
              << ',' << csv_number(s.diversity.mean_nearest) << ',' << csv_number(s.posterior_mmd)
              << '\n';
  }
}

// The table for people, under the model's and the protocol's description.
void print_text(const CompareArgs& a, const IkModel& model, Eigen::Index poses,
                const ReferencePosteriorOptions& ro, std::int64_t defined,
                const std::vector<Row>& rows) {
  std::printf("model      %s (%s, %d DOF, robot %s)\n", a.model.c_str(), model.method().c_str(),
              model.dof(), model.robot().id().c_str());
  std::printf("protocol   first %lld test poses x k = %d solutions each, seed %llu\n",
              static_cast<long long>(poses), a.k, static_cast<unsigned long long>(a.seed));
  std::printf(
      "posterior  %lld prior draws, radius %g, <= %lld kept per target, defined on "
      "%lld of %lld poses (>= %d samples); unbiased MMD^2, IMQ h^2 = {0.05, 0.2, 0.9}, "
      "angles wrapped to (-pi, pi]\n",
      static_cast<long long>(ro.samples), ro.radius, static_cast<long long>(ro.max_per_target),
      static_cast<long long>(defined), static_cast<long long>(poses), kMinReferenceSamples);
  std::printf("%-15s %8s %8s %10s %10s %10s %9s %9s %9s\n", "solver", "success", "<=1e-9", "rmse",
              "median_us", "p99_us", "diversity", "nn_div", "post_mmd");
  for (const Row& r : rows) {
    const SolutionReport& s = r.report;
    std::printf("%-15s %8.4f %8.4f %10.3e %10.1f %10.1f %9.4f %9.4f %9.4f\n", r.solver.c_str(),
                s.success.solution_rate, s.success_strict.solution_rate, s.rmse,
                s.times.per_pose.median_us, s.times.per_pose.p99_us, s.diversity.mean_pairwise,
                s.diversity.mean_nearest, s.posterior_mmd);
  }
  std::printf(
      "success: fraction of solutions with error <= 1e-6; rmse: sqrt(mean error^2) "
      "(Euclidean; unrefined for inn); times per solve(pose, k); diversity: mean "
      "pairwise wrapped joint distance (rad), nn_div: to the nearest other solution\n");
}

void run_compare(const CompareArgs& a, const std::shared_ptr<const IkModel>& model) {
  DataSplits data = dataset_of(*model);
  if (a.poses > data.test.size()) {
    throw std::invalid_argument("--poses: the model's test split has " +
                                std::to_string(data.test.size()) + " poses, asked for " +
                                std::to_string(a.poses));
  }
  const RowMatrixXd poses = data.test.pose.topRows(a.poses);

  // The reference posterior first: its options are checked before any work.
  ReferencePosteriorOptions ro;
  ro.samples = a.reference_samples;
  ro.radius = a.radius;
  ro.seed = a.seed;
  const ReferencePosterior reference(model->shared_robot(), model->prior(), ro);
  std::vector<PosteriorTarget> targets;
  targets.reserve(static_cast<std::size_t>(poses.rows()));
  std::int64_t defined = 0;
  for (Eigen::Index i = 0; i < poses.rows(); ++i) {
    targets.push_back(reference.target(poses.row(i).transpose()));
    defined += targets.back().defined() ? 1 : 0;
  }

  std::vector<Row> rows;
  {
    SolveOptions o;
    o.refine_seeds = false;
    o.seed = a.seed;
    o.temperature = a.temperature;
    const IkSolver inn(model, o);
    rows.push_back({"inn", summarize_solutions(solve_each(inn, poses, a.k), &targets)});
  }
  {
    SolveOptions o;
    o.seed = a.seed;
    o.temperature = a.temperature;
    const IkSolver inn(model, o);
    rows.push_back({"inn+refine", summarize_solutions(solve_each(inn, poses, a.k), &targets)});
  }
  {
    NewtonOptions o;
    o.seed = a.seed;
    const NewtonRaphsonSolver newton(model->shared_robot(), model->prior(), o);
    rows.push_back(
        {"newton-raphson", summarize_solutions(solve_each(newton, poses, a.k), &targets)});
  }
  {
    const LookupSolver lookup(model->shared_robot(), model->prior(), std::move(data.train));
    rows.push_back(
        {"lookup+refine", summarize_solutions(solve_each(lookup, poses, a.k), &targets)});
  }

  for (const Row& r : rows) {
    // Posterior MMD may be undefined (NaN: too few reference samples); a
    // non-finite error is a failure, never printed as a result.
    if (!std::isfinite(r.report.rmse)) {
      throw std::runtime_error("compare: " + r.solver + " gave non-finite joints");
    }
  }
  if (a.json) {
    print_json(a, rows, poses.rows(), ro, defined);
  } else if (a.csv) {
    print_csv(rows);
  } else {
    print_text(a, *model, poses.rows(), ro, defined, rows);
  }
}

}  // namespace

void add_compare_command(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  auto r = std::make_shared<CompareRobotArgs>();
  CLI::App* cmd = app.add_subcommand(
      "compare",
      "Compare the INN (with and without refinement), Newton-Raphson and lookup+refine "
      "on the same test poses");
  cmd->add_option("--model", a->model, "Model file");
  // Model-free solvers on a URDF arm (compare_robot.cpp).
  add_robot_options(cmd, &r->robot, false);
  cmd->add_option("--solvers", r->solvers, "With --robot: comma-separated model-free solvers");
  cmd->add_option("--time-cap-ms", r->time_cap_ms, "With --robot: time for k solutions (ms)");
  add_lookup_options(cmd, &r->lookup);
  cmd->add_option("--poses", a->poses, "Use the first N test poses")
      ->check(CLI::Range(std::int64_t{1}, std::int64_t{1} << 31));
  cmd->add_option("-k", a->k,
                  "Solutions per pose (at most 1000: the diversity and posterior-MMD "
                  "metrics cost k^2 per pose)")
      ->check(CLI::Range(1, kMaxMetricSolutions));
  cmd->add_option("--seed", a->seed,
                  "Seed of the latent draws, the Newton-Raphson starts "
                  "and the reference posterior")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--reference-samples", a->reference_samples,
                  "Prior draws of the reference posterior (rejection sampling)")
      ->check(CLI::Range(std::int64_t{1000}, std::int64_t{1} << 31));
  cmd->add_option("--radius", a->radius, "Acceptance radius of the reference posterior")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--temperature", a->temperature,
                  "Conditional models: latents z ~ N(0, t^2 I) for the inn rows (default 1)");
  auto* json = cmd->add_flag("--json", a->json, "Print JSON");
  auto* csv = cmd->add_flag("--csv", a->csv, "Print CSV (one line per solver)");
  json->excludes(csv);
  csv->excludes(json);
  cmd->callback([a, r, cmd] {
    if (r->robot.urdf.empty() && a->model.empty()) {
      throw std::invalid_argument("compare: give --model, --robot, or both (a spatial model)");
    }
    // A model's file carries its robot; --robot, if given, must be that one.
    const std::shared_ptr<const IkModel> model =
        a->model.empty() ? nullptr : load_model_option(a->model, r->robot);
    if (model && !spatial_chain_of(*model)) return run_compare(*a, model);
    // The planar protocol's settings mean nothing on a URDF arm: refused, not
    // ignored (its reference is many restarts: eval/restart_reference.hpp).
    for (const char* planar_only : {"--radius", "--reference-samples", "--csv"}) {
      if (cmd->count(planar_only)) {
        throw std::invalid_argument(
            std::string(planar_only) +
            ": only for a planar model (compare --robot has no such setting)");
      }
    }
    if (!model && cmd->count("--temperature")) {
      throw std::invalid_argument("--temperature: only with a conditional --model (its latents)");
    }
    r->model = a->model;  // a learned model of that robot: one more row
    r->temperature = a->temperature;
    if (cmd->count("--poses")) r->targets = static_cast<int>(a->poses);
    if (cmd->count("-k")) r->k = a->k;
    r->seed = a->seed;
    r->json = a->json;
    run_compare_robot(*r, model);
  });
}

}  // namespace innik::cli
