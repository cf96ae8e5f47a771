// innik::Solver: the one front door for every robot and every seeder.
//
//   auto robot = innik::load_urdf("robots/panda.urdf");     // or paper_arm(4)
//   innik::Solver solver(std::move(robot));                  // or a model
//   innik::Solutions s = solver.solve(pose, 10);             // k distinct
//   innik::Solutions n = solver.solve_near(pose, q_now);     // nearest first
//
// Behind it is the restart loop (restarts.hpp): a local method (bounded LM
// by default) run from a seeder's starts: a learned model's seeds, a lookup
// table's nearest rows, or uniform random starts within the joint limits,
// until k distinct solutions are accepted or the budget (a wall-clock cap
// or a count of starts) runs out. Every setting that makes it work on a
// spatial arm is a default here, so a user writes no constants.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "innik/core/matrix.hpp"
#include "innik/model/model.hpp"
#include "innik/robot/kinematics.hpp"
#include "innik/solve/restarts.hpp"
#include "innik/solve/solutions.hpp"

namespace innik {

struct SolverOptions {
  // Wall-clock cap of one solve (s), in [0, kMaxTimeCap] (restarts.hpp);
  // 0: none, and then
  // max_starts must bound the solve. The loop checks it between local runs.
  double time_cap = 5e-3;
  // At most this many starts per solve (local runs), >= 0; 0: no count,
  // time_cap bounds the solve. With time_cap = 0 the result depends only on
  // the seed, the pose and these options, never on the machine's load.
  int max_starts = 0;
  // Converged: position error <= position_tolerance (the robot's length
  // unit) and rotation error <= rotation_tolerance (rad, full-pose tasks),
  // within the joint limits. Each > 0 and finite.
  double position_tolerance = 1e-6;
  double rotation_tolerance = 1e-6;
  // Two accepted solutions are distinct when some joint differs by more
  // than this (rad or m), > 0.
  double distinct = 1e-2;
  // The local method: "bounded-lm" (ours), "newton", "slsqp", "kdl-nr-jl",
  // "kdl-lma" (model_free.hpp). A learned model or a lookup table seeds
  // the bounded LM only.
  std::string local_method = "bounded-lm";
  // Iterations of the bounded LM per start, >= 1 (25: TRAC-IK's budget
  // split into many short runs, measured best on Panda: docs/spatial.md).
  int max_iterations = 25;
  // A lookup table of this many configurations as the seeder (>= 0; 0:
  // none). Not with a model.
  std::int64_t lookup_rows = 0;
  // Seeds a model or table brings per solve: starts_per_k · k, >= 1.
  int starts_per_k = 4;
  // Conditional models: latents z ~ N(0, τ²I), τ > 0 and finite.
  double temperature = 1.0;
  // Random starts and latent draws; with the pose it fixes the starts.
  std::uint64_t seed = 0;
  // A user predicate on each converged, distinct solution (a collision
  // check, a task constraint: MoveIt's solution callback). Rejected ones
  // do not count towards k. Called from the solving thread; with
  // solve_batch it must be thread-safe. Empty: accept all.
  std::function<bool(const Eigen::VectorXd& joints)> accept;

  // False, with the reason in *why (when not null), naming the field.
  bool is_valid(std::string* why) const;
};

// Immutable after construction; solve(), solve_near() and solve_batch() are
// const and thread-safe.
class Solver {
 public:
  // Random starts within robot's limits. Throws std::invalid_argument
  // naming "robot" (null, or a local method that does not suit it) or the
  // invalid option.
  explicit Solver(std::shared_ptr<const Robot> robot, SolverOptions options = {});
  // A learned model's seeds first (ex-post or conditional), on the robot
  // the model carries. Throws std::invalid_argument naming "model" (null)
  // or the invalid option.
  explicit Solver(std::shared_ptr<const IkModel> model, SolverOptions options = {});

  // Up to k distinct accepted solutions for pose (robot().pose_dim()
  // values: x,y,z,qw,qx,qy,qz for a full spatial pose, x,y,z for
  // position-only, x,y planar), in the order found; when none is accepted,
  // the single best one (converged = false). Solutions::summary says why
  // the solve stopped. A target out of reach is no error. Throws
  // std::invalid_argument naming "pose" (size, non-finite, a quaternion
  // far from unit norm) or "k" (k < 1 or k > kMaxSolutions).
  Solutions solve(const Eigen::VectorXd& pose, int k) const;
  // A full-pose target as a transform of the tip in the base frame.
  Solutions solve(const Eigen::Isometry3d& base_T_tip, int k) const;

  // The solution nearest q_current first (TRAC-IK's CartToJnt(q_init),
  // MoveIt's seed state: what keeps a trajectory continuous): the first
  // start is q_current (clamped into the limits), and the solutions come
  // back ordered by Euclidean joint distance to q_current. Throws as
  // solve(), and naming "q_current" (size, non-finite).
  Solutions solve_near(const Eigen::VectorXd& pose, const Eigen::VectorXd& q_current,
                       int k = 1) const;

  // solve() for every row of poses (P × pose_dim), over `threads` threads
  // (0: all cores); element i equals solve(poses.row(i), k) when the budget
  // is a count of starts (time_cap = 0).
  std::vector<Solutions> solve_batch(const RowMatrixXd& poses, int k, int threads = 0) const;

  const Robot& robot() const { return *robot_; }
  const std::shared_ptr<const Robot>& shared_robot() const { return robot_; }
  const SolverOptions& options() const { return options_; }
  // "bounded-lm", "lookup", "model:<method>", ...: what seeds the loop.
  std::string name() const;

 private:
  Solutions run(const Eigen::VectorXd& pose, int k, const Eigen::VectorXd* near) const;

  std::shared_ptr<const Robot> robot_;
  SolverOptions options_;
  std::shared_ptr<const LocalIk> local_;
};

}  // namespace innik
