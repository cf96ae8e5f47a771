// Version of innik and of the libraries it was built against.
#pragma once

#include <string>

namespace innik {

// "0.1.0".
std::string version();
// One line: innik's version and those of Eigen, Ceres, NLopt and
// nlohmann-json, as compiled and (NLopt) as linked.
std::string build_info();

}  // namespace innik
