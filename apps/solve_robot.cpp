#include "solve_robot.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "common.hpp"
#include "innik/eval/bench_ik.hpp"
#include "innik/robot/pose_target.hpp"
#include "innik/solve/model_free.hpp"
#include "innik/solve/robot_solver.hpp"
#include "solution_json.hpp"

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

namespace {

bool has_finite_limit(const Robot& robot) {
  return robot.lower_limits().array().isFinite().any() ||
         robot.upper_limits().array().isFinite().any();
}

// The local method: the named solver, or refine() with --backend /
// --seed-pull, which only bounded-lm and lookup (our refinement) take.
std::unique_ptr<LocalIk> make_local(const SolveRobotArgs& a,
                                    const std::shared_ptr<const SpatialChain>& robot) {
  const bool ours = a.solver == "bounded-lm" || a.solver == "lookup";
  const bool refine_settings = !a.backend.empty() || a.seed_pull_given;
  if (!ours && (refine_settings || a.no_refine)) {
    throw std::invalid_argument(std::string(a.no_refine          ? "--no-refine"
                                            : !a.backend.empty() ? "--backend"
                                                                 : "--seed-pull") +
                                ": only --solver bounded-lm or lookup take it; " + a.solver +
                                " has its own local method");
  }
  if (a.no_refine && a.solver != "lookup") {
    throw std::invalid_argument(
        "--no-refine: with --robot only --solver lookup has seeds worth returning unrefined");
  }
  if (!refine_settings) {
    try {
      return make_model_free_ik(a.solver, robot, a.tolerance, a.time_cap_ms * 1e-3, a.lookup);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--solver: ") + e.what());
    }
  }
  RefineOptions ro;
  try {
    ro.backend =
        a.backend.empty() ? RefineBackend::kBoundedLM : refine_backend_from_name(a.backend);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--") + e.what());
  }
  if (ro.backend == RefineBackend::kTinySolver && has_finite_limit(*robot)) {
    throw std::invalid_argument(
        "--backend: tiny takes no bounds and this chain has joint limits (use bounded or ceres)");
  }
  if (!(a.seed_pull >= 0) || !std::isfinite(a.seed_pull)) {
    throw std::invalid_argument("--seed-pull: must be finite and >= 0");
  }
  ro.tolerance = a.tolerance;
  ro.max_iterations = 25;  // per start, as bounded-lm (model_free.cpp)
  ro.seed_pull = a.seed_pull;
  std::string why;
  if (!ro.is_valid(&why)) throw std::invalid_argument("--" + why);
  auto local = make_refine_ik(robot, ro);
  return a.solver == "lookup" ? make_lookup_ik(std::move(local), a.lookup) : std::move(local);
}

RestartOptions restart_options(const SolveRobotArgs& a) {
  RestartOptions o;
  o.k = a.k;
  o.time_cap = a.time_cap_ms * 1e-3;
  o.tolerance = a.tolerance;
  o.seed = a.seed;
  if (a.solver == "kdl-nr-jl") o.max_starts = std::max(1, a.k) * 64;
  return o;
}

// --no-refine: the lookup table's k nearest rows as they are (as the INN's
// seeds without refinement), each judged by its own pose error.
Solutions unrefined_lookup(const LocalIk& local, const Eigen::VectorXd& target,
                           const SolveRobotArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const PoseTable& table = *lookup_table(local);
  if (a.k > table.size()) {
    throw std::invalid_argument("-k: at most the lookup table's " + std::to_string(table.size()) +
                                " rows (--lookup-rows)");
  }
  const Robot& robot = local.robot();
  Solutions s;
  s.pose = target;
  Eigen::VectorXd e(robot.error_dim());
  for (std::int64_t row : table.nearest(target, a.k)) {
    Solution x;
    x.seed = x.joints = table.theta().row(row).transpose();
    robot.pose_error(x.joints.data(), target.data(), e.data(), nullptr);
    x.seed_error = x.error = e.norm();
    x.converged = x.error <= a.tolerance && within_robot_limits(robot, x.joints.data());
    x.iterations = 0;
    s.solutions.push_back(std::move(x));
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

// --near: the front door's solve_near (robot_solver.hpp) with the named
// local method or lookup table; the solutions come back nearest first.
Solutions solve_near(const SolveRobotArgs& a, const std::shared_ptr<const SpatialChain>& robot,
                     const Eigen::VectorXd& target, const Eigen::VectorXd& near) {
  if (!a.backend.empty() || a.seed_pull_given || a.no_refine) {
    throw std::invalid_argument(std::string(a.no_refine          ? "--no-refine"
                                            : !a.backend.empty() ? "--backend"
                                                                 : "--seed-pull") +
                                ": not with --near (it runs the solver's own local method)");
  }
  SolverOptions o;
  o.time_cap = a.time_cap_ms * 1e-3;
  o.position_tolerance = o.rotation_tolerance = a.tolerance;
  o.seed = a.seed;
  if (a.solver == "lookup") {
    o.lookup_rows = a.lookup.rows;
    o.starts_per_k = a.lookup.starts_per_k;
  } else {
    o.local_method = a.solver;
  }
  try {
    return Solver(robot, o).solve_near(target, near, a.k);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--near: ") + e.what());
  }
}

}  // namespace

void run_solve_robot(const SolveRobotArgs& a) {
  const auto robot = load_robot(a.robot);
  const Eigen::VectorXd target = parse_spatial_pose(a.pose, *robot);
  if (!(a.time_cap_ms > 0)) throw std::invalid_argument("--time-cap-ms: must be > 0");
  const bool near = !a.near.empty();
  const Eigen::VectorXd q_near =
      near ? parse_values(a.near, robot->dof(), "--near") : Eigen::VectorXd();
  const std::unique_ptr<LocalIk> local = near ? nullptr : make_local(a, robot);
  const Solutions s = near          ? solve_near(a, robot, target, q_near)
                      : a.no_refine ? unrefined_lookup(*local, target, a)
                                    : solve_with_restarts(*local, target, restart_options(a));
  nlohmann::json rows = nlohmann::json::array();
  for (const Solution& x : s.solutions) {
    rows.push_back(solution_json(x, *robot, target));
    if (near) rows.back()["distance_to_near"] = (x.joints - q_near).norm();
  }
  if (a.json) {
    nlohmann::json j = {
        {"robot", a.robot.urdf},    {"chain", robot->id()},
        {"solver", a.solver},       {"local_method", near ? a.solver : local->name()},
        {"pose", to_json(target)},  {"k", a.k},
        {"tolerance", a.tolerance}, {"solutions", rows}};
    j.update(solve_summary_json(s));
    if (near) j["near"] = to_json(q_near);
    print_result_json(j);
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
                x["position_error"].get<double>(), x.value("rotation_error", 0.0),
                x["converged"].get<bool>() ? "converged" : "NOT converged",
                x["within_limits"].get<bool>() ? "" : " (outside limits)");
  }
  std::printf("%d of %d distinct solutions within limits in %.3f ms (%s, %d starts)%s\n",
              s.num_converged(), a.k, 1e3 * s.seconds,
              solve_termination_name(s.summary.termination), s.summary.starts,
              near ? "; nearest to --near first" : "");
}

}  // namespace innik::cli
