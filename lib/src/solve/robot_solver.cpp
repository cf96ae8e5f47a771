#include "innik/solve/robot_solver.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "innik/core/parallel.hpp"
#include "innik/robot/pose_target.hpp"
#include "innik/solve/lookup_ik.hpp"
#include "innik/solve/model_free.hpp"
#include "innik/solve/model_seeded_ik.hpp"
#include "innik/solve/solver.hpp"
#include "solve/checks.hpp"

namespace innik {
namespace {

bool full_pose(const Robot& robot) { return robot.error_dim() == 6; }

// The local method stops once ‖e‖ falls below the tighter tolerance, so
// both parts are within theirs; the loop then judges each part on its own.
double local_tolerance(const Robot& robot, const SolverOptions& o) {
  return full_pose(robot) ? std::min(o.position_tolerance, o.rotation_tolerance)
                          : o.position_tolerance;
}

// kdl-nr-jl loops internally for this long per start when no cap is set.
constexpr double kKdlRunCap = 5e-3;

std::shared_ptr<const LocalIk> make_local(const std::shared_ptr<const Robot>& robot,
                                          const std::shared_ptr<const IkModel>& model,
                                          const SolverOptions& o) {
  const double tolerance = local_tolerance(*robot, o);
  if (model) {
    if (o.local_method != "bounded-lm") {
      throw std::invalid_argument("local_method: a model seeds the bounded LM only, got '" +
                                  o.local_method + "'");
    }
    if (o.lookup_rows > 0) {
      throw std::invalid_argument(
          "lookup_rows: a model or a lookup table seeds the loop, not both");
    }
    ModelSeedOptions seeds;
    seeds.starts_per_k = o.starts_per_k;
    seeds.temperature = o.temperature;
    seeds.seed = o.seed;
    return make_model_seeded_ik(model, tolerance, seeds, o.max_iterations);
  }
  if (o.lookup_rows > 0) {
    if (o.local_method != "bounded-lm") {
      throw std::invalid_argument("local_method: a lookup table seeds the bounded LM only, got '" +
                                  o.local_method + "'");
    }
    PoseTableOptions table;
    table.rows = o.lookup_rows;
    table.seed = o.seed;
    table.starts_per_k = o.starts_per_k;
    return make_lookup_ik(robot, tolerance, table, o.max_iterations);
  }
  if (o.local_method == "bounded-lm") return make_bounded_lm_ik(robot, tolerance, o.max_iterations);
  if (o.local_method == "lookup") {
    throw std::invalid_argument("local_method: 'lookup' is a seeder: set lookup_rows");
  }
  try {
    return make_model_free_ik(o.local_method, robot, tolerance,
                              o.time_cap > 0 ? o.time_cap : kKdlRunCap);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("local_method: ") + e.what());
  }
}

// Farther from the base than every link laid end to end: no start can
// reach it, so one start gives the best effort and the solve stops.
bool beyond_reach(const Robot& robot, const Eigen::VectorXd& pose) {
  const double distance = pose.head(std::min<Eigen::Index>(3, pose.size())).norm();
  return distance > robot.reach() * (1 + 1e-9);
}

// Runs of the local method from q_current (each continuing the last) before
// other starts: a target on a joint limit can take more than one run's
// iterations from there, and a fresh start lands far from q_current
// (measured: 99.83 % of bench-ik --near targets near with 1 run, docs/spatial.md).
constexpr int kNearRuns = 4;

}  // namespace

bool SolverOptions::is_valid(std::string* why) const {
  std::ostringstream msg;
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (!(time_cap >= 0 && time_cap <= kMaxTimeCap)) {
    msg << "time_cap: must be in [0, " << kMaxTimeCap << "] s (0: no cap), got " << time_cap;
  } else if (max_starts < 0 || max_starts >= kUnlimitedStarts) {
    msg << "max_starts: must be in [0, " << kUnlimitedStarts - 1 << "] (0: no count), got "
        << max_starts;
  } else if (time_cap == 0 && max_starts == 0) {
    msg << "time_cap: 0 (no cap) needs max_starts >= 1 to bound the solve";
  } else if (!positive(position_tolerance)) {
    msg << "position_tolerance: must be finite and > 0, got " << position_tolerance;
  } else if (!positive(rotation_tolerance)) {
    msg << "rotation_tolerance: must be finite and > 0, got " << rotation_tolerance;
  } else if (!positive(distinct)) {
    msg << "distinct: must be finite and > 0, got " << distinct;
  } else if (max_iterations < 1) {
    msg << "max_iterations: must be >= 1, got " << max_iterations;
  } else if (lookup_rows < 0) {
    msg << "lookup_rows: must be >= 0 (0: no table), got " << lookup_rows;
  } else if (starts_per_k < 1) {
    msg << "starts_per_k: must be >= 1, got " << starts_per_k;
  } else if (!(temperature > 0 && temperature <= kMaxTemperature)) {
    msg << "temperature: must be > 0 and <= " << kMaxTemperature << ", got " << temperature;
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

Solver::Solver(std::shared_ptr<const Robot> robot, SolverOptions options)
    : robot_(std::move(robot)), options_(std::move(options)) {
  if (!robot_) throw std::invalid_argument("robot: null");
  std::string why;
  if (!options_.is_valid(&why)) throw std::invalid_argument(why);
  local_ = make_local(robot_, nullptr, options_);
}

Solver::Solver(std::shared_ptr<const IkModel> model, SolverOptions options)
    : options_(std::move(options)) {
  if (!model) throw std::invalid_argument("model: null");
  robot_ = model->shared_robot();
  std::string why;
  if (!options_.is_valid(&why)) throw std::invalid_argument(why);
  local_ = make_local(robot_, model, options_);
}

std::string Solver::name() const { return local_->name(); }

Solutions Solver::run(const Eigen::VectorXd& pose, int k, const Eigen::VectorXd* near) const {
  detail::check_k(k, kMaxSolutions);
  const Eigen::VectorXd target = detail::checked_target(*robot_, pose);
  RestartOptions ro;
  ro.k = k;
  ro.time_cap = options_.time_cap;
  ro.max_starts = options_.max_starts > 0 ? options_.max_starts : kUnlimitedStarts;
  ro.tolerance = options_.position_tolerance;
  ro.rotation_tolerance = full_pose(*robot_) ? options_.rotation_tolerance : 0;
  ro.distinct = options_.distinct;
  ro.seed = options_.seed;
  ro.accept = options_.accept;
  if (near) {
    ro.first_starts.push_back(*near);
    ro.first_start_runs = kNearRuns;
  }
  const bool unreachable = beyond_reach(*robot_, target);
  if (unreachable) ro.max_starts = 1;
  Solutions s = solve_with_restarts(*local_, target, ro);
  if (unreachable) s.summary.termination = SolveTermination::kUnreachable;
  return s;
}

Solutions Solver::solve(const Eigen::VectorXd& pose, int k) const { return run(pose, k, nullptr); }

Solutions Solver::solve(const Eigen::Isometry3d& base_T_tip, int k) const {
  if (robot_->pose_dim() != 7) {
    throw std::invalid_argument("pose: a transform needs a full-pose chain; this one takes " +
                                std::to_string(robot_->pose_dim()) + " values");
  }
  return run(pose_target(base_T_tip, "pose").values, k, nullptr);
}

Solutions Solver::solve_near(const Eigen::VectorXd& pose, const Eigen::VectorXd& q_current,
                             int k) const {
  if (q_current.size() != robot_->dof()) {
    throw std::invalid_argument("q_current: expected " + std::to_string(robot_->dof()) +
                                " joint values, got " + std::to_string(q_current.size()));
  }
  for (Eigen::Index j = 0; j < q_current.size(); ++j) {
    if (!std::isfinite(q_current[j])) {
      throw std::invalid_argument("q_current[" + std::to_string(j) + "]: must be finite");
    }
  }
  Solutions s = run(pose, k, &q_current);
  std::stable_sort(
      s.solutions.begin(), s.solutions.end(), [&](const Solution& a, const Solution& b) {
        return (a.joints - q_current).squaredNorm() < (b.joints - q_current).squaredNorm();
      });
  return s;
}

std::vector<Solutions> Solver::solve_batch(const RowMatrixXd& poses, int k, int threads) const {
  if (poses.cols() != robot_->pose_dim()) {
    throw std::invalid_argument("poses: expected " + std::to_string(robot_->pose_dim()) +
                                " columns, got " + std::to_string(poses.cols()));
  }
  detail::check_k(k, kMaxSolutions);
  std::vector<Solutions> out(static_cast<std::size_t>(poses.rows()));
  parallel_for(poses.rows(), threads, 1, [&](int, std::int64_t begin, std::int64_t end) {
    for (std::int64_t i = begin; i < end; ++i) {
      out[static_cast<std::size_t>(i)] = run(poses.row(i).transpose(), k, nullptr);
    }
  });
  return out;
}

}  // namespace innik
