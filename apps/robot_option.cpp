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

namespace {

void refuse_chain_options_without_robot(const RobotArgs& args) {
  if (!args.base.empty() || !args.tip.empty() || args.position_only) {
    throw std::invalid_argument("--base, --tip and --position-only need --robot FILE");
  }
}

}  // namespace

std::shared_ptr<const Robot> load_robot_or_paper_arm(const RobotArgs& args, int dof) {
  if (!args.urdf.empty()) return load_robot(args);
  refuse_chain_options_without_robot(args);
  return std::make_shared<PlanarChain>(paper_arm(dof));
}

std::shared_ptr<const IkModel> load_model_option(const std::string& path, const RobotArgs& args) {
  if (args.urdf.empty()) {
    refuse_chain_options_without_robot(args);
    return std::make_shared<const IkModel>(load_model(path));
  }
  const std::shared_ptr<const SpatialChain> chain = load_robot(args);
  // Checked here so that the refusal names the option, not only the file.
  const std::string id = model_robot_id(path);
  if (chain->id() != id) {
    throw std::invalid_argument("--robot: " + args.urdf + " gives the chain " + chain->id() +
                                ", but " + path + " is a model of " + id +
                                " (another URDF file, chain or task)");
  }
  return std::make_shared<const IkModel>(load_model(path, chain));
}

std::shared_ptr<const SpatialChain> spatial_chain_of(const IkModel& model) {
  return std::dynamic_pointer_cast<const SpatialChain>(model.shared_robot());
}

JointPrior robot_prior(const std::string& kind, const Robot& robot) {
  if (kind == "uniform" && dynamic_cast<const PlanarChain*>(&robot)) {
    throw std::invalid_argument("--prior uniform: needs --robot (a URDF chain)");
  }
  try {
    return prior_for(kind, robot);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--") + e.what());  // names the option
  }
}

}  // namespace innik::cli
