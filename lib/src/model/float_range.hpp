// The check that a loaded model fits the float network (private).
#pragma once

#include "innik/model/model.hpp"

namespace innik::detail {

// Throws std::invalid_argument naming the part (robot, density, inn) when
// values that are finite as doubles overflow the float network on the
// model's own inputs: link lengths whose poses exceed float, a density whose
// draws exceed it, weights or biases whose outputs become inf or NaN. Runs
// the network on a fixed sample of prior draws (a few microseconds).
void check_float_range(const IkModel& model);

}  // namespace innik::detail
