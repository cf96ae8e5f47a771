// --robot FILE (a URDF) with --base/--tip/--position-only, shared by the
// model-free commands (solve, bench-ik, plot solutions).
#pragma once

#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "innik/robot/spatial_chain.hpp"

namespace innik::cli {

struct RobotArgs {
  std::string urdf, base, tip;
  bool position_only = false;
};

// Adds --robot (required when `required`), --base, --tip, --position-only.
void add_robot_options(CLI::App* cmd, RobotArgs* args, bool required);
// Loads the chain; throws std::invalid_argument naming the file.
std::shared_ptr<const SpatialChain> load_robot(const RobotArgs& args);

}  // namespace innik::cli
