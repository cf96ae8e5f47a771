#include "innik/train/density_spec.hpp"

#include <nlohmann/json.hpp>

namespace innik {

bool is_mixture(DensityKind kind) {
  return kind == DensityKind::kGaussianMixture || kind == DensityKind::kConditionalGaussianMixture;
}

ExPostDensitySpec density_spec_for_fit(const std::string& text, std::uint64_t seed,
                                       std::int64_t samples) {
  ExPostDensitySpec spec = parse_density_spec(text);
  spec.mixture.seed = seed;
  spec.max_samples = samples >= 0 ? samples : is_mixture(spec.kind) ? kMixtureSamples : 0;
  return spec;
}

std::string density_fit_to_json(const ExPostDensitySpec& spec, const ExPostFitReport& r) {
  nlohmann::json j = {{"density", density_spec_name(spec)},
                      {"samples", r.samples},
                      {"regularized", r.regularized},
                      {"message", r.message}};
  if (is_mixture(spec.kind)) {
    j["components"] = r.mixture.components;
    j["component_choice"] = spec.components > 0 ? "given" : "bic";
    j["candidate_components"] = r.mixture.candidate_components;
    j["candidate_bic"] = r.mixture.candidate_bic;
    j["iterations"] = r.mixture.iterations;
    j["converged"] = r.mixture.converged;
    j["log_likelihood"] = r.mixture.log_likelihood;
    j["seed"] = spec.mixture.seed;
  }
  return j.dump();
}

}  // namespace innik
