// The latent density a training run or a refit fits, as its name is given
// (parse_density_spec's syntax), with the defaults every caller shares.
#pragma once

#include <cstdint>
#include <string>

#include "innik/train/expost.hpp"

namespace innik {

// Mixtures are fitted on the first 65536 training samples unless told
// otherwise: EM over ten candidate K on all 2^20 would take minutes, and
// 65536 samples estimate 10 components of at most 6 dimensions (28
// parameters each) closely.
inline constexpr std::int64_t kMixtureSamples = 65536;

bool is_mixture(DensityKind kind);

// parse_density_spec(text) with the mixtures' seed and the sample cap
// (samples < 0: all rows for Gaussians, kMixtureSamples for mixtures).
// Throws std::invalid_argument naming "density".
ExPostDensitySpec density_spec_for_fit(const std::string& text, std::uint64_t seed,
                                       std::int64_t samples = -1);

// What a fit saw, as JSON text: a model's recipe ("density_fit").
std::string density_fit_to_json(const ExPostDensitySpec& spec, const ExPostFitReport& report);

}  // namespace innik
