#include "solve_robot.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "common.hpp"
#include "innik/eval/bench_ik.hpp"
#include "innik/robot/pose_target.hpp"
#include "innik/solve/model_free.hpp"

namespace innik::cli {

Eigen::VectorXd parse_spatial_pose(const std::string& text, const Robot& robot) {
  // One place checks and normalises targets (robot/pose_target.hpp).
  const PoseTarget target = parse_pose_target(text, "--pose");
  if (target.values.size() != robot.pose_dim()) {
    throw std::invalid_argument("--pose: this chain's task takes " +
                                std::to_string(robot.pose_dim()) + " values (" +
                                (robot.pose_dim() == 7 ? "x,y,z,qw,qx,qy,qz" : "x,y,z") +
                                "), got " + std::to_string(target.values.size()));
  }
  return target.values;
}

void run_solve_robot(const SolveRobotArgs& a) {
  const auto robot = load_robot(a.robot);
  const Eigen::VectorXd target = parse_spatial_pose(a.pose, *robot);
  if (!(a.time_cap_ms > 0)) throw std::invalid_argument("--time-cap-ms: must be > 0");
  std::unique_ptr<LocalIk> local;
  try {
    local = make_model_free_ik(a.solver, robot, a.tolerance, a.time_cap_ms * 1e-3);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--solver: ") + e.what());
  }
  RestartOptions o;
  o.k = a.k;
  o.time_cap = a.time_cap_ms * 1e-3;
  o.tolerance = a.tolerance;
  o.seed = a.seed;
  if (a.solver == "kdl-nr-jl") o.max_starts = std::max(1, a.k) * 64;
  const Solutions s = solve_with_restarts(*local, target, o);
  nlohmann::json rows = nlohmann::json::array();
  for (const Solution& x : s.solutions) {
    double p = 0, r = 0;
    split_pose_error(*robot, x.joints.data(), target.data(), &p, &r);
    rows.push_back({{"joints", to_json(x.joints)},
                    {"seed", to_json(x.seed)},
                    {"position_error", p},
                    {"rotation_error", r},
                    {"error", x.error},
                    {"within_limits", within_robot_limits(*robot, x.joints.data())},
                    {"converged", x.converged},
                    {"iterations", x.iterations},
                    {"seconds", x.seconds}});
  }
  if (a.json) {
    nlohmann::json j = {{"robot", a.robot.urdf},
                        {"chain", robot->id()},
                        {"solver", a.solver},
                        {"pose", to_json(target)},
                        {"k", a.k},
                        {"tolerance", a.tolerance},
                        {"solutions", rows},
                        {"converged", s.num_converged()},
                        {"seconds", s.seconds}};
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("target (%s) on %s with %s, k = %d\n", a.pose.c_str(), a.robot.urdf.c_str(),
              a.solver.c_str(), a.k);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& x = rows[i];
    std::string joints;
    char buf[32];
    for (double v : x["joints"]) {
      std::snprintf(buf, sizeof buf, "%s%.4f", joints.empty() ? "" : " ", v);
      joints += buf;
    }
    std::printf("%3zu  %-60s pos %.2e m  rot %.2e rad  %s%s\n", i + 1, joints.c_str(),
                x["position_error"].get<double>(), x["rotation_error"].get<double>(),
                x["converged"].get<bool>() ? "converged" : "NOT converged",
                x["within_limits"].get<bool>() ? "" : " (outside limits)");
  }
  std::printf("%d of %d distinct solutions within limits in %.3f ms\n", s.num_converged(), a.k,
              1e3 * s.seconds);
}

}  // namespace innik::cli
