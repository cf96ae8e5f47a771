// The --density option shared by train, refit, eval and ablate.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "innik/train/expost.hpp"

namespace innik::cli {

// Mixtures are fitted on the first 65536 training samples unless --samples
// says otherwise: EM over ten candidate K on all 2^20 would take minutes,
// and 65536 samples estimate 10 components of at most 6 dimensions (28
// parameters each) closely.
inline constexpr std::int64_t kMixtureSamples = 65536;

bool is_mixture(DensityKind kind);

// parse_density_spec(text) with the mixtures' seed and the sample cap
// (samples < 0: all for Gaussians, kMixtureSamples for mixtures). Throws
// std::invalid_argument naming --density.
ExPostDensitySpec density_spec_from_cli(const std::string& text, std::uint64_t seed,
                                        std::int64_t samples = -1);

// What a fit saw, for a model's recipe ("density_fit") and --json output.
nlohmann::json density_fit_json(const ExPostDensitySpec& spec, const ExPostFitReport& report);

}  // namespace innik::cli
