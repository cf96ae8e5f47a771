#include "innik/data/resample.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "innik/core/random.hpp"
#include "innik/core/random_streams.hpp"

namespace innik {

bool ResampleOptions::is_valid(std::string* why) const {
  std::ostringstream msg;
  if (!(cap >= 1) || !std::isfinite(cap)) {
    msg << "cap: must be finite and >= 1, got " << cap;
  } else if (bins < 1 || bins > 1024) {
    msg << "bins: must be in [1, 1024], got " << bins;
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

Dataset resample_inverse_density(const Dataset& data, const ResampleOptions& o) {
  std::string why;
  if (!o.is_valid(&why)) throw std::invalid_argument(why);
  const Eigen::Index N = data.size();
  if (N < 1 || data.pose.rows() != N) throw std::invalid_argument("data: empty or inconsistent");
  const int dims = std::min<int>(3, static_cast<int>(data.pose.cols()));
  const Eigen::VectorXd lo = data.pose.leftCols(dims).colwise().minCoeff();
  const Eigen::VectorXd hi = data.pose.leftCols(dims).colwise().maxCoeff();
  std::vector<std::int64_t> cell(N);
  std::size_t cells = 1;
  for (int d = 0; d < dims; ++d) cells *= static_cast<std::size_t>(o.bins);
  std::vector<std::int64_t> count(cells, 0);
  for (Eigen::Index i = 0; i < N; ++i) {
    std::int64_t c = 0;
    for (int d = 0; d < dims; ++d) {
      const double span = std::max(hi[d] - lo[d], 1e-12);
      const int b =
          std::min(o.bins - 1, static_cast<int>((data.pose(i, d) - lo[d]) / span * o.bins));
      c = c * o.bins + b;
    }
    cell[i] = c;
    ++count[c];
  }
  const double c_max = double(*std::max_element(count.begin(), count.end()));
  std::vector<double> cumulative(N);
  double total = 0;
  for (Eigen::Index i = 0; i < N; ++i) {
    total += std::min(o.cap, c_max / double(count[cell[i]]));
    cumulative[i] = total;
  }
  Rng rng(stream_seed(o.seed, StreamDomain::kResample));
  Dataset out;
  out.theta.resize(N, data.theta.cols());
  out.pose.resize(N, data.pose.cols());
  for (Eigen::Index r = 0; r < N; ++r) {
    const double u = rng.uniform() * total;
    const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), u);
    const Eigen::Index i = std::min<Eigen::Index>(N - 1, it - cumulative.begin());
    out.theta.row(r) = data.theta.row(i);
    out.pose.row(r) = data.pose.row(i);
  }
  return out;
}

}  // namespace innik
