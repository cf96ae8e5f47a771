// The model-free solvers by name, for the CLI (solve, compare, bench-ik):
// each is a local method (restarts.hpp) run from the mid-limit seed and
// then random restarts.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "innik/solve/lookup_ik.hpp"
#include "innik/solve/restarts.hpp"

namespace innik {

// "bounded-lm" (ours), "newton" (damped NR with limits: with restarts
// TRAC-IK's KDL-RR), "slsqp" (NLopt LD_SLSQP), "kdl-nr-jl", "kdl-lma"
// (KDL's; need a SpatialChain with the full pose task), "lookup" (bounded-lm
// seeded from a pose-feature table built with `lookup`: lookup_ik.hpp).
// time_cap (s) is used by kdl-nr-jl, which loops internally. Throws
// std::invalid_argument naming "solver" for another name and "robot" when
// the robot does not suit the solver.
std::unique_ptr<LocalIk> make_model_free_ik(const std::string& name,
                                            std::shared_ptr<const Robot> robot, double tolerance,
                                            double time_cap, const PoseTableOptions& lookup = {});
// The accepted names, in the order above.
std::vector<std::string> model_free_ik_names();

}  // namespace innik
