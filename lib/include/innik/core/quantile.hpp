// The one quantile rule of every printed median, p95 and p99 (eval,
// eval --robot, compare, bench-ik, the seed errors): linear interpolation
// between order statistics, numpy's default.
#pragma once

#include <vector>

namespace innik {

// The q-quantile (0 <= q <= 1) of values by linear interpolation between
// order statistics (position q·(n − 1) of the sorted values; "type 7" of
// Hyndman & Fan). NaN for no values. Throws std::invalid_argument naming "q"
// outside [0, 1].
double quantile(std::vector<double> values, double q);

}  // namespace innik
