// InnConfig <-> JSON, the one home of the network's shape as text (private
// to the library): the model file's "inn" metadata and the checkpoint's run
// context both use it.
#pragma once

#include <nlohmann/json.hpp>

#include "innik/nn/inn.hpp"

namespace innik::detail {

// {"dim", "blocks", "hidden", "hidden_layers", "clamp", "seed"}.
nlohmann::json inn_config_to_json(const InnConfig& config);

// The inverse. Throws std::invalid_argument naming the key when j is not an
// object of exactly those keys with values of the right type and range, or
// the config is invalid (InnConfig::is_valid).
InnConfig inn_config_from_json(const nlohmann::json& j);

}  // namespace innik::detail
