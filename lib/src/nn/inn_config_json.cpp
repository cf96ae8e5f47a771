#include "nn/inn_config_json.hpp"

#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace innik::detail {
namespace {

using json = nlohmann::json;

const char* const kKeys[] = {"dim", "blocks", "hidden", "hidden_layers", "clamp", "seed"};

const json& field(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end()) throw std::invalid_argument(std::string("missing \"") + key + "\"");
  return *it;
}

int int_field(const json& j, const char* key) {
  const json& value = field(j, key);
  const bool fits = value.is_number_unsigned()
                        ? value.get<std::uint64_t>() <=
                              static_cast<std::uint64_t>(std::numeric_limits<int>::max())
                        : value.is_number_integer() &&
                              value.get<std::int64_t>() >= std::numeric_limits<int>::min() &&
                              value.get<std::int64_t>() <= std::numeric_limits<int>::max();
  if (!fits) {
    throw std::invalid_argument(std::string("\"") + key + "\" is not an integer in the int range");
  }
  return value.get<int>();
}

}  // namespace

json inn_config_to_json(const InnConfig& c) {
  return {{"dim", c.dim},
          {"blocks", c.blocks},
          {"hidden", c.hidden},
          {"hidden_layers", c.hidden_layers},
          {"clamp", c.clamp},
          {"seed", c.seed}};
}

InnConfig inn_config_from_json(const json& j) {
  if (!j.is_object()) throw std::invalid_argument("is not a JSON object");
  for (const auto& item : j.items()) {
    bool known = false;
    for (const char* key : kKeys) known = known || item.key() == key;
    if (!known) {
      throw std::invalid_argument("unknown key " + json(item.key()).dump(-1, ' ', false,
                                                                         json::error_handler_t::replace));
    }
  }
  InnConfig config;
  config.dim = int_field(j, "dim");
  config.blocks = int_field(j, "blocks");
  config.hidden = int_field(j, "hidden");
  config.hidden_layers = int_field(j, "hidden_layers");
  const json& clamp = field(j, "clamp");
  if (!clamp.is_number()) throw std::invalid_argument("\"clamp\" is not a number");
  config.clamp = clamp.get<double>();
  const json& seed = field(j, "seed");
  if (seed.is_number_unsigned()) {
    config.seed = seed.get<std::uint64_t>();
  } else if (seed.is_number_integer() && seed.get<std::int64_t>() >= 0) {
    config.seed = static_cast<std::uint64_t>(seed.get<std::int64_t>());
  } else {
    throw std::invalid_argument("\"seed\" is not a non-negative integer");
  }
  std::string why;
  if (!config.is_valid(&why)) throw std::invalid_argument(why);
  return config;
}

}  // namespace innik::detail
