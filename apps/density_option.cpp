#include "density_option.hpp"

#include <stdexcept>

namespace innik::cli {

ExPostDensitySpec density_spec_from_cli(const std::string& text, std::uint64_t seed,
                                        std::int64_t samples) {
  try {
    return density_spec_for_fit(text, seed, samples);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--") + e.what());
  }
}

nlohmann::json density_fit_json(const ExPostDensitySpec& spec, const ExPostFitReport& report) {
  return nlohmann::json::parse(density_fit_to_json(spec, report));
}

}  // namespace innik::cli
