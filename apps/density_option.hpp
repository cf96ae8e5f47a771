// The --density option shared by train, refit, eval and ablate: the
// library's density_spec_for_fit with the refusal naming the option.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "innik/train/density_spec.hpp"

namespace innik::cli {

// density_spec_for_fit(text, seed, samples); throws std::invalid_argument
// naming --density.
ExPostDensitySpec density_spec_from_cli(const std::string& text, std::uint64_t seed,
                                        std::int64_t samples = -1);

// density_fit_to_json as a JSON value, for --json output and recipes.
nlohmann::json density_fit_json(const ExPostDensitySpec& spec, const ExPostFitReport& report);

}  // namespace innik::cli
