// innik refit: replace a model's latent density without retraining. The
// training set is regenerated from the model's recipe (as eval
// --refit-density does), its latents z = g_z(θ) recomputed with the stored
// network, the new density fitted to them and the model written (atomically)
// with everything else unchanged but the recipe's density fields.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "common.hpp"
#include "density_option.hpp"
#include "innik/train/expost.hpp"

namespace innik::cli {
namespace {

struct RefitArgs {
  std::string model, density, out;
  std::uint64_t seed = 0;
  std::int64_t samples = -1;  // -1: all rows for Gaussians, kMixtureSamples for mixtures
  bool json = false, quiet = false;
};

void run_refit(const RefitArgs& a) {
  if (a.out.empty()) throw std::invalid_argument("--out: a model file name is required");
  // --out may be --model: the model is read whole, refitted and replaced
  // atomically, by design (see --help).
  check_output_path("--out", a.out);
  const ExPostDensitySpec spec = density_spec_from_cli(a.density, a.seed, a.samples);
  const IkModel loaded = load_model(a.model);
  require_expost(loaded, "--model", "refit replaces an ex-post model's density");
  const DataSplits data = dataset_of(loaded);
  ExPostFitReport fit;
  std::shared_ptr<const LatentDensity> density =
      fit_expost_density(spec, loaded.inn(), data.train, &fit);
  ModelProvenance provenance = loaded.provenance();
  nlohmann::json recipe = nlohmann::json::parse(provenance.recipe_json);
  if (!recipe.is_object()) recipe = nlohmann::json::object();
  const nlohmann::json previous = recipe.contains("density") ? recipe["density"] : nlohmann::json();
  recipe["density"] = density_spec_name(spec);
  recipe["density_fit"] = density_fit_json(spec, fit);
  recipe["density_fit"]["refit_from"] = {{"model", a.model}, {"density", previous}};
  provenance.recipe_json = recipe.dump();
  save_model(a.out, loaded.with_density(std::move(density), std::move(provenance)));
  if (a.json) {
    std::cout << recipe["density_fit"].dump(2) << "\n";
  } else if (!a.quiet) {
    std::fprintf(stderr, "%s\nwrote %s\n", fit.message.c_str(), a.out.c_str());
  }
}

}  // namespace

void add_refit_command(CLI::App& app) {
  auto a = std::make_shared<RefitArgs>();
  CLI::App* cmd =
      app.add_subcommand("refit",
                         "Replace a model's latent density (refit on its training latents) without "
                         "retraining the network");
  cmd->add_option("--model", a->model, "Model file to read")->required()->check(CLI::ExistingFile);
  cmd->add_option("--density", a->density,
                  "standard-normal, gaussian, conditional-gaussian, gmm[:K] or "
                  "conditional-gmm[:K] (K in 1..64; without it K is chosen by BIC over 1..10)")
      ->required();
  cmd->add_option("--out", a->out, "Model file to write (may equal --model)")->required();
  cmd->add_option("--seed", a->seed, "Seed of the mixtures' k-means++ initialisation");
  cmd->add_option("--samples", a->samples,
                  "Fit on the first N training samples (default: all for Gaussians, 65536 "
                  "for mixtures)")
      ->check(CLI::Range(std::int64_t{2}, std::int64_t{1} << 31));
  cmd->add_flag("--json", a->json, "Print what the fit saw as JSON");
  cmd->add_flag("--quiet", a->quiet, "No summary line");
  cmd->callback([a] { run_refit(*a); });
}

}  // namespace innik::cli
