// innik plot solutions --robot: a spatial arm's k model-free solutions as
// link polylines in two orthographic views (front x–z, top x–y), target
// frame marked.
#pragma once

#include "solve_robot.hpp"
#include "svg.hpp"

namespace innik::cli {

// Solves (solve_robot's solvers) and draws; a.json is ignored.
Svg spatial_solutions_svg(const SolveRobotArgs& a);

}  // namespace innik::cli
