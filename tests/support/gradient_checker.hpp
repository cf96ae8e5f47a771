// One reusable gradient checker for the whole suite (after Ceres'
// gradient_checker.h): central differences of a scalar function of a flat
// parameter vector, Richardson-extrapolated from steps h and h/2 so that the
// truncation error is O(h⁴) and h can stay large enough (1e-4) for roundoff
// eps·|f|/h to be ~1e-11 (smaller steps where a kink lies within h); compared entry by entry with
// the analytic gradient by |Ja - Jn| / max(|Ja|, |Jn|), entries below `floor` in both compared
// absolutely (relative error of a zero gradient is meaningless).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>
#include <string>

namespace innik::testing {

struct GradientCheckResult {
  double max_relative_error = 0.0;
  Eigen::Index worst_index = -1;
  double analytic = 0.0, numeric = 0.0;
  std::string report() const {
    std::ostringstream out;
    out << "max relative error " << max_relative_error << " at index " << worst_index
        << " (analytic " << analytic << ", numeric " << numeric << ")";
    return out.str();
  }
};

// f maps x to a scalar; analytic is df/dx at x. Checks every entry, or
// `max_entries` of them spread evenly when x is large.
inline GradientCheckResult check_gradient(const std::function<double(const Eigen::VectorXd&)>& f,
                                          const Eigen::VectorXd& x, const Eigen::VectorXd& analytic,
                                          double step = 1e-4, double floor = 1e-4,
                                          Eigen::Index max_entries = 400) {
  GradientCheckResult result;
  const Eigen::Index n = x.size();
  const Eigen::Index stride = std::max<Eigen::Index>(1, n / max_entries);
  Eigen::VectorXd probe = x;
  for (Eigen::Index i = 0; i < n; i += stride) {
    const double h = step * std::max(1.0, std::abs(x[i]));
    auto central = [&](double dh) {
      probe[i] = x[i] + dh;
      const double up = f(probe);
      probe[i] = x[i] - dh;
      const double down = f(probe);
      probe[i] = x[i];
      return (up - down) / (2 * dh);
    };
    // Richardson from (h, h/2); where the two disagree the function has a
    // kink (a ReLU switching) within h, so smaller steps are tried and the
    // most self-consistent estimate is kept.
    double numeric = 0, best_spread = INFINITY;
    for (double hk = h; hk >= h * 1e-3; hk /= 10) {
      const double d1 = central(hk), d2 = central(hk / 2);
      const double spread = std::abs(d1 - d2);
      if (spread < best_spread) {
        best_spread = spread;
        numeric = (4 * d2 - d1) / 3;
      }
      if (spread <= 1e-3 * std::max(std::abs(d2), floor)) break;
    }
    const double scale = std::max({std::abs(analytic[i]), std::abs(numeric), floor});
    const double err = std::abs(analytic[i] - numeric) / scale;
    if (err > result.max_relative_error || result.worst_index < 0) {
      result.max_relative_error = err;
      result.worst_index = i;
      result.analytic = analytic[i];
      result.numeric = numeric;
    }
  }
  return result;
}

}  // namespace innik::testing
