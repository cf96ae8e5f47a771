// --robot FILE (a URDF) with --base/--tip/--position-only, shared by the
// model-free commands (solve, bench-ik, plot solutions) and by the commands
// that load a model (--model), whose file carries its robot.
#pragma once

#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "innik/model/model.hpp"
#include "innik/robot/prior.hpp"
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

// The robot of the commands that also serve the paper's arms (data, train):
// the URDF chain when --robot is given, else the planar arm of `dof` joints.
// --base, --tip and --position-only without --robot are refused.
std::shared_ptr<const Robot> load_robot_or_paper_arm(const RobotArgs& args, int dof);

// The model of --model. Its file carries its robot, so --robot is
// optional; given, its chain must be the model's (refused naming --robot).
// Files written before the URDF was stored need --robot. --base, --tip and
// --position-only without --robot are refused.
std::shared_ptr<const IkModel> load_model_option(const std::string& path, const RobotArgs& args);

// The model's URDF chain, or null for a planar arm.
std::shared_ptr<const SpatialChain> spatial_chain_of(const IkModel& model);

// --prior uniform|gaussian; empty: the robot's default (prior_for), the
// refusal naming --prior.
JointPrior robot_prior(const std::string& kind, const Robot& robot);

}  // namespace innik::cli
