// The one writer of a solution as JSON (solve --model and solve --robot).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "innik/robot/kinematics.hpp"
#include "innik/solve/solutions.hpp"

namespace innik::cli {

// seed, seed_error, joints, error, converged, termination (why refinement or
// the local method stopped), iterations, seconds; on a spatial chain also
// position_error (m), rotation_error (rad, full pose) and within_limits,
// recomputed from the robot at target.
nlohmann::json solution_json(const Solution& x, const Robot& robot, const Eigen::VectorXd& target);

// The whole solve's summary fields: converged, termination, starts,
// rejected, seconds.
nlohmann::json solve_summary_json(const Solutions& s);

}  // namespace innik::cli
