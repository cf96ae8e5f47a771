#include "innik/solve/model_free.hpp"

#include <stdexcept>

#include "innik/robot/spatial_chain.hpp"
#include "innik/solve/kdl_ik.hpp"

namespace innik {

std::vector<std::string> model_free_ik_names() {
  return {"bounded-lm", "newton", "slsqp", "kdl-nr-jl", "kdl-lma", "lookup"};
}

std::unique_ptr<LocalIk> make_model_free_ik(const std::string& name,
                                            std::shared_ptr<const Robot> robot, double tolerance,
                                            double time_cap, const PoseTableOptions& lookup) {
  if (!robot) throw std::invalid_argument("robot: null");
  // 25 iterations per start: a start that has not converged by then is
  // rarely worth more than a fresh one (bench-ik, Panda, 1000 targets on a
  // loaded machine: 15 → 98.8 %, 25 → 99.8 %, 40 → 99.7 %, 100 → 99.4 %
  // solved within 5 ms; docs/spatial.md).
  if (name == "bounded-lm") return make_bounded_lm_ik(robot, tolerance, 25);
  if (name == "lookup") return make_lookup_ik(robot, tolerance, lookup, 25);
  if (name == "newton") return make_newton_ik(robot, tolerance);
  if (name == "slsqp") return make_slsqp_ik(robot, tolerance);
  if (name == "kdl-nr-jl" || name == "kdl-lma") {
    auto chain = std::dynamic_pointer_cast<const SpatialChain>(robot);
    if (!chain) throw std::invalid_argument("robot: " + name + " needs a spatial (URDF) chain");
    return name == "kdl-lma" ? make_kdl_lma_ik(chain, tolerance)
                             : make_kdl_nr_jl_ik(chain, tolerance, time_cap);
  }
  std::string names;
  for (const std::string& n : model_free_ik_names()) names += (names.empty() ? "" : ", ") + n;
  throw std::invalid_argument("solver: unknown '" + name + "' (expected one of " + names + ")");
}

}  // namespace innik
