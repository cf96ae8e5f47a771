// innik solve --robot: the model-free solvers on a URDF arm (cmd_solve.cpp
// dispatches here when --robot is given).
#pragma once

#include <cstdint>
#include <string>

#include "innik/solve/lookup_ik.hpp"
#include "robot_option.hpp"

namespace innik::cli {

struct SolveRobotArgs {
  RobotArgs robot;
  std::string pose, solver = "bounded-lm";
  // --near q1,...,qn: the current configuration; solutions nearest first.
  std::string near;
  int k = 10;
  double time_cap_ms = 5, tolerance = 1e-6;
  std::uint64_t seed = 0;
  bool json = false;
  // Refinement settings (bounded-lm and lookup only): "" keeps the fast
  // bounded LM; a name or seed_pull > 0 runs refine() with them.
  std::string backend;
  double seed_pull = 0;
  bool seed_pull_given = false;
  // lookup only: the table's nearest rows, unrefined.
  bool no_refine = false;
  PoseTableOptions lookup;
};

void run_solve_robot(const SolveRobotArgs& a);

// Parses --pose for robot with parse_pose_target: x,y,z (position-only
// task) or x,y,z,qw,qx,qy,qz, the quaternion normalised when its norm is
// within 1e-3 of 1 and refused otherwise; the count must be the task's.
// Throws std::invalid_argument naming --pose.
Eigen::VectorXd parse_spatial_pose(const std::string& text, const Robot& robot);

}  // namespace innik::cli
