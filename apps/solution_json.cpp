#include "solution_json.hpp"

#include "common.hpp"
#include "innik/robot/ik_error.hpp"
#include "innik/robot/spatial_chain.hpp"
#include "innik/solve/restarts.hpp"

namespace innik::cli {

nlohmann::json solution_json(const Solution& x, const Robot& robot, const Eigen::VectorXd& target) {
  nlohmann::json j = {
      {"seed", to_json(x.seed)},     {"seed_error", x.seed_error},
      {"joints", to_json(x.joints)}, {"error", x.error},
      {"converged", x.converged},    {"termination", refine_termination_name(x.termination)},
      {"iterations", x.iterations},  {"seconds", x.seconds}};
  if (dynamic_cast<const SpatialChain*>(&robot)) {
    double position = 0, rotation = 0;
    split_pose_error(robot, x.joints.data(), target.data(), &position, &rotation);
    j["position_error"] = position;
    if (robot.error_dim() == 6) j["rotation_error"] = rotation;
    j["within_limits"] = within_robot_limits(robot, x.joints.data());
  }
  return j;
}

nlohmann::json solve_summary_json(const Solutions& s) {
  return {{"converged", s.num_converged()},
          {"termination", solve_termination_name(s.summary.termination)},
          {"starts", s.summary.starts},
          {"rejected", s.summary.rejected},
          {"seconds", s.seconds}};
}

}  // namespace innik::cli
