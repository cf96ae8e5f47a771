// EpochReport <-> JSON, the one home of a training epoch's record as text
// (private to the library): checkpoints and summaries of every training
// method (train.cpp, conditional_train.cpp) use it.
#pragma once

#include <nlohmann/json.hpp>

#include "innik/train/train.hpp"

namespace innik::detail {

nlohmann::json report_json(const EpochReport& r);
// The inverse; throws nlohmann::json::exception for a missing field.
EpochReport report_from_json(const nlohmann::json& j);

}  // namespace innik::detail
