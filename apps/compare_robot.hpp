// innik compare --robot: the model-free solvers on a URDF arm, k distinct
// solutions per target within a time cap (cmd_compare.cpp dispatches here).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "innik/model/model.hpp"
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
  // The file name of the learned model passed to run_compare_robot.
  std::string model;
  double temperature = 1.0;
  bool json = false;
};

// model: a learned model of a URDF arm (--model), or null. With it, one row
// more, its seeds in front of the bounded LM (solve/model_seeded_ik.hpp),
// and the arm is the model's (a.robot, if given, was checked to be it).
void run_compare_robot(const CompareRobotArgs& a, std::shared_ptr<const IkModel> model);

}  // namespace innik::cli
