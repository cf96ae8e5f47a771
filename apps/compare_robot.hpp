// innik compare --robot: the model-free solvers on a URDF arm, k distinct
// solutions per target within a time cap (cmd_compare.cpp dispatches here).
#pragma once

#include <cstdint>
#include <string>

#include "innik/solve/lookup_ik.hpp"
#include "robot_option.hpp"

namespace innik::cli {

struct CompareRobotArgs {
  RobotArgs robot;
  int targets = 200, k = 10;
  double time_cap_ms = 1, tolerance = 1e-6;
  std::uint64_t seed = 0;
  std::string solvers = "bounded-lm,newton,slsqp,kdl-lma,lookup";
  PoseTableOptions lookup;
  bool json = false;
};

void run_compare_robot(const CompareRobotArgs& a);

}  // namespace innik::cli
