#include "innik/core/quantile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace innik {

double quantile(std::vector<double> values, double q) {
  if (!(q >= 0 && q <= 1)) {
    std::ostringstream msg;
    msg << "q: must be in [0, 1], got " << q;
    throw std::invalid_argument(msg.str());
  }
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double pos = q * static_cast<double>(values.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  return values[lo] + frac * (values[hi] - values[lo]);
}

}  // namespace innik
