#include "robot_option.hpp"

#include "innik/robot/urdf.hpp"

namespace innik::cli {

void add_robot_options(CLI::App* cmd, RobotArgs* args, bool required) {
  auto* robot = cmd->add_option("--robot", args->urdf, "Robot URDF file (e.g. robots/panda.urdf)");
  if (required) robot->required();
  cmd->add_option("--base", args->base, "Base link of the chain (default: the URDF's root)");
  cmd->add_option("--tip", args->tip, "Tip link of the chain (default: end of the only chain)");
  cmd->add_flag("--position-only", args->position_only,
                "Target the tip's position only (--pose x,y,z)");
}

std::shared_ptr<const SpatialChain> load_robot(const RobotArgs& args) {
  UrdfOptions o;
  o.base = args.base;
  o.tip = args.tip;
  o.task = args.position_only ? PoseTask::kPosition : PoseTask::kFull;
  return load_urdf(args.urdf, o);
}

}  // namespace innik::cli
