// libFuzzer target for the URDF loader (issue 26): any bytes either parse
// into a chain whose kinematics is finite at the middle of its limits, or
// throw std::invalid_argument with a one-line message. Anything else (a
// crash, a stack overflow, a sanitizer report, another exception, a message
// that spans lines) is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "innik/robot/urdf.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  std::unique_ptr<innik::SpatialChain> chain;
  try {
    chain = innik::parse_urdf(bytes, "fuzz.urdf");
  } catch (const std::invalid_argument& e) {
    if (std::string_view(e.what()).find('\n') != std::string_view::npos) std::abort();
    return 0;
  }
  std::vector<double> theta(static_cast<std::size_t>(chain->dof()));
  for (int i = 0; i < chain->dof(); ++i) {
    const double lo = chain->lower_limits()[i], hi = chain->upper_limits()[i];
    theta[static_cast<std::size_t>(i)] = std::isfinite(lo) && std::isfinite(hi) ? (lo + hi) / 2 : 0;
  }
  Eigen::Isometry3d tip;
  chain->tip_pose(theta.data(), &tip, nullptr);
  if (!tip.matrix().allFinite()) std::abort();
  return 0;
}
