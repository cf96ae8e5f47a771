#include "innik/core/version.hpp"

#include <ceres/version.h>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <nlopt.hpp>
#include <sstream>

namespace innik {

std::string version() { return "0.1.0"; }

std::string build_info() {
  int major = 0, minor = 0, bugfix = 0;
  nlopt::version(major, minor, bugfix);
  std::ostringstream out;
  out << "innik " << version() << " (Eigen " << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION
      << "." << EIGEN_MINOR_VERSION << ", Ceres " << CERES_VERSION_STRING << ", NLopt " << major
      << "." << minor << "." << bugfix << ", nlohmann-json " << NLOHMANN_JSON_VERSION_MAJOR << "."
      << NLOHMANN_JSON_VERSION_MINOR << "." << NLOHMANN_JSON_VERSION_PATCH << ")";
  return out.str();
}

}  // namespace innik
