// innik fk: the tip pose of one joint configuration of a URDF arm, printed
// as x,y,z,qw,qx,qy,qz (x,y,z for --position-only): the text --pose reads,
// so `innik solve --pose "$(innik fk ...)"` round-trips.
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "common.hpp"
#include "innik/solve/restarts.hpp"
#include "robot_option.hpp"

namespace innik::cli {
namespace {

struct FkArgs {
  RobotArgs robot;
  std::string joints;
  bool json = false;
};

std::string pose_text(const Eigen::VectorXd& pose) {
  std::string text;
  char buf[32];
  for (Eigen::Index i = 0; i < pose.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%.17g", i ? "," : "", pose[i]);
    text += buf;
  }
  return text;
}

void run_fk(const FkArgs& a) {
  const auto robot = load_robot(a.robot);
  const Eigen::VectorXd q = parse_values(a.joints, robot->dof(), "--joints");
  const Eigen::VectorXd pose = robot->forward(q);
  if (!pose.allFinite()) throw std::runtime_error("fk: the pose is not finite for --joints");
  const bool within = within_robot_limits(*robot, q.data());
  if (a.json) {
    const nlohmann::json j = {{"robot", a.robot.urdf},
                              {"chain", robot->id()},
                              {"joints", to_json(q)},
                              {"pose", to_json(pose)},
                              {"within_limits", within}};
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("%s\n", pose_text(pose).c_str());
  if (!within) std::fprintf(stderr, "innik: note: --joints lie outside the joint limits\n");
}

}  // namespace

void add_fk_command(CLI::App& app) {
  auto a = std::make_shared<FkArgs>();
  CLI::App* cmd = app.add_subcommand(
      "fk", "Forward kinematics: the tip pose (x,y,z,qw,qx,qy,qz) of joint values on a URDF arm");
  add_robot_options(cmd, &a->robot, true);
  cmd->add_option("--joints", a->joints, "Joint values q1,...,qn (rad or m), comma-separated")
      ->required();
  cmd->add_flag("--json", a->json, "Print JSON");
  cmd->callback([a] { run_fk(*a); });
}

}  // namespace innik::cli
