// innik ablate: the latent density ablation. For each DOF and both trained
// networks (INN 1: models/planarN-bidirectional.innik, INN 2:
// models/planarN-expost.innik), each density is fitted to the network's
// training latents (nothing is retrained, no file is written) and scored on
// the same first P test poses:
//   rmse      unrefined IK RMSE, the paper's protocol (metrics.hpp: k latent
//             draws per pose, Euclidean)
//   post_mmd  posterior MMD² of the k unrefined solutions against the
//             rejection-sampled reference (solution_metrics.hpp, as compare)
//   success, diversity  after Ceres refinement (IkSolver's default), as
//             compare reports them
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "density_option.hpp"
#include "innik/eval/metrics.hpp"
#include "innik/eval/solution_metrics.hpp"
#include "innik/solve/solver.hpp"
#include "innik/train/expost.hpp"

namespace innik::cli {
namespace {

struct AblateArgs {
  std::string dofs = "4,5,6";
  std::string models_dir = "models";
  std::string densities = "standard-normal,gaussian,conditional-gaussian,gmm,conditional-gmm";
  std::int64_t poses = 1000;
  int k = 10;
  std::uint64_t seed = 0;
  std::int64_t fit_samples = -1;  // all for Gaussians, kMixtureSamples for mixtures
  std::int64_t reference_samples = ReferencePosteriorOptions{}.samples;
  bool json = false;
};

struct Cell {
  int dof = 0;
  std::string inn, model_file, density;
  int components = 0;  // mixtures: K fitted
  double fit_seconds = 0;
  double rmse = 0, posterior_mmd = 0, success = 0, diversity = 0, diversity_unrefined = 0;
};

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// --dof: a comma-separated list of integers.
std::vector<int> parse_dofs(const std::string& text) {
  std::vector<int> dofs;
  for (const std::string& d : split(text)) {
    try {
      dofs.push_back(std::stoi(d));
    } catch (const std::exception&) {
      throw std::invalid_argument("--dof: '" + d + "' is not an integer");
    }
  }
  return dofs;
}

void print_json(const AblateArgs& a, const std::vector<Cell>& cells) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const Cell& c : cells) {
    rows.push_back({{"dof", c.dof},
                    {"inn", c.inn},
                    {"model", c.model_file},
                    {"density", c.density},
                    {"components", c.components},
                    {"fit_seconds", c.fit_seconds},
                    {"rmse", c.rmse},
                    {"posterior_mmd", c.posterior_mmd},
                    {"diversity_unrefined", c.diversity_unrefined},
                    {"success", c.success},
                    {"diversity", c.diversity}});
  }
  const nlohmann::ordered_json j = {{"poses", a.poses},
                                    {"k", a.k},
                                    {"seed", a.seed},
                                    {"fit_samples", a.fit_samples},
                                    {"reference_samples", a.reference_samples},
                                    {"rows", rows}};
  std::cout << j.dump(2) << "\n";
}

// The Markdown table under a line on the protocol.
void print_table(const AblateArgs& a, const std::vector<Cell>& cells) {
  const std::string fitted =
      a.fit_samples > 0 ? "every density fitted on the first " + std::to_string(a.fit_samples) +
                              " training latents"
                        : "Gaussians fitted on all training latents, mixtures on the first " +
                              std::to_string(kMixtureSamples);
  std::printf(
      "first %lld test poses x k = %d, seed %llu; %s, K by BIC over 1..10 unless "
      "given; reference posterior %lld prior draws, radius %g\n\n",
      static_cast<long long>(a.poses), a.k, static_cast<unsigned long long>(a.seed), fitted.c_str(),
      static_cast<long long>(a.reference_samples), ReferencePosteriorOptions{}.radius);
  std::printf(
      "| DOF | INN | density | K | unrefined RMSE | posterior MMD | diversity (seeds) "
      "| success (refined) | diversity (refined) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const Cell& c : cells) {
    const std::string k = c.components > 0 ? std::to_string(c.components) : "";
    std::printf("| %d | %s | %s | %s | %.4f | %.4f | %.3f | %.4f | %.3f |\n", c.dof, c.inn.c_str(),
                c.density.c_str(), k.c_str(), c.rmse, c.posterior_mmd, c.diversity_unrefined,
                c.success, c.diversity);
  }
}

void run_ablate(const AblateArgs& a) {
  const std::vector<int> dofs = parse_dofs(a.dofs);
  std::vector<std::string> densities = split(a.densities);
  if (dofs.empty()) throw std::invalid_argument("--dof: no DOF given");
  if (densities.empty()) throw std::invalid_argument("--densities: none given");
  for (const std::string& d : densities) density_spec_from_cli(d, a.seed);  // checked up front

  const std::vector<std::pair<std::string, std::string>> inns = {{"INN 1", "bidirectional"},
                                                                 {"INN 2", "expost"}};
  std::vector<Cell> cells;
  for (const int dof : dofs) {
    for (const auto& [inn_name, method] : inns) {
      const std::string file =
          a.models_dir + "/planar" + std::to_string(dof) + "-" + method + ".innik";
      const IkModel base = load_model(file);
      require_expost(base, file, "ablate compares ex-post densities");
      const DataSplits data = dataset_of(base);
      if (a.poses > data.test.size()) {
        throw std::invalid_argument("--poses: " + file + " has " +
                                    std::to_string(data.test.size()) + " test poses");
      }
      const RowMatrixXd poses = data.test.pose.topRows(a.poses);
      ReferencePosteriorOptions ro;
      ro.samples = a.reference_samples;
      ro.seed = a.seed;
      const ReferencePosterior reference(base.shared_robot(), base.prior(), ro);
      std::vector<PosteriorTarget> targets;
      for (Eigen::Index i = 0; i < poses.rows(); ++i) {
        targets.push_back(reference.target(poses.row(i).transpose()));
      }
      for (const std::string& name : densities) {
        const ExPostDensitySpec spec = density_spec_from_cli(name, a.seed, a.fit_samples);
        const auto start = std::chrono::steady_clock::now();
        ExPostFitReport fit;
        const auto model = std::make_shared<const IkModel>(base.with_density(
            fit_expost_density(spec, base.inn(), data.train, &fit), base.provenance()));
        Cell c;
        c.dof = dof;
        c.inn = inn_name;
        c.model_file = file;
        c.density = density_spec_name(spec);
        c.components = is_mixture(spec.kind) ? fit.mixture.components : 0;
        c.fit_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

        EvalOptions eo;
        eo.samples_per_pose = a.k;
        eo.seed = a.seed;
        eo.max_poses = a.poses;
        c.rmse = evaluate_model(*model, data.test, eo).own_density.rmse;

        SolveOptions unrefined;
        unrefined.refine_seeds = false;
        unrefined.seed = a.seed;
        const SolutionReport seeds =
            summarize_solutions(solve_each(IkSolver(model, unrefined), poses, a.k), &targets);
        c.posterior_mmd = seeds.posterior_mmd;
        c.diversity_unrefined = seeds.diversity.mean_pairwise;
        SolveOptions refined;
        refined.seed = a.seed;
        const SolutionReport solved =
            summarize_solutions(solve_each(IkSolver(model, refined), poses, a.k), &targets);
        c.success = solved.success.solution_rate;
        c.diversity = solved.diversity.mean_pairwise;
        if (!a.json) {
          std::fprintf(stderr, "%d DOF %s %-22s fitted in %.1fs: %s\n", dof, inn_name.c_str(),
                       c.density.c_str(), c.fit_seconds, fit.message.c_str());
        }
        cells.push_back(c);
      }
    }
  }

  if (a.json) {
    print_json(a, cells);
  } else {
    print_table(a, cells);
  }
}

}  // namespace

void add_ablate_command(CLI::App& app) {
  auto a = std::make_shared<AblateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "ablate",
      "Latent density ablation: refit each density on the committed INN 1 and INN 2 models "
      "and score unrefined RMSE, posterior MMD, and success and diversity after refinement");
  cmd->add_option("--dof", a->dofs, "Comma-separated DOFs (models/planarN-*.innik)");
  cmd->add_option("--models-dir", a->models_dir, "Directory of the committed models");
  cmd->add_option("--densities", a->densities,
                  "Comma-separated --density values (gmm:K fixes K; gmm chooses it by BIC)");
  cmd->add_option("--poses", a->poses, "Score on the first N test poses")
      ->check(CLI::Range(std::int64_t{1}, std::int64_t{1} << 31));
  cmd->add_option(
         "-k", a->k,
         "Solutions (latent draws) per pose (at most 1000: the diversity and posterior-MMD "
         "metrics cost k^2 per pose)")
      ->check(CLI::Range(2, kMaxMetricSolutions));
  cmd->add_option("--seed", a->seed,
                  "Seed of the latent draws, the EM initialisation and the "
                  "reference posterior");
  cmd->add_option("--fit-samples", a->fit_samples,
                  "Fit every density on the first N training latents (default: all for "
                  "Gaussians, 65536 for mixtures)")
      ->check(CLI::Range(std::int64_t{2}, std::int64_t{1} << 31));
  cmd->add_option("--reference-samples", a->reference_samples,
                  "Prior draws of the reference posterior (rejection sampling)")
      ->check(CLI::Range(std::int64_t{1000}, std::int64_t{1} << 31));
  cmd->add_flag("--json", a->json, "Print JSON");
  cmd->callback([a] { run_ablate(*a); });
}

}  // namespace innik::cli
