// The result type every IK solver returns (the INN solver and the
// Newton–Raphson baseline alike), so metrics and apps treat them the same.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "innik/solve/termination.hpp"

namespace innik {

// Largest k one solve call accepts, for every solver: k solutions of dof
// values are allocated per call, so a limit keeps an absurd k an error
// instead of running out of memory.
inline constexpr int kMaxSolutions = 100000;

// One solution for one target pose. Angles in rad, errors in the robot's
// length unit (Euclidean end-effector distance ‖fk(θ) − pose‖).
struct Solution {
  Eigen::VectorXd seed;    // where refinement started: the INN's θ̂ (unrefined)
                           // or the baseline's random start
  double seed_error = -1;  // ‖fk(seed) − pose‖
  Eigen::VectorXd joints;  // θ*, the refined solution
  double error = -1;       // ‖fk(θ*) − pose‖
  bool converged = false;  // error <= the solver's tolerance (and within limits):
                           // is_converged() of refine.hpp
  RefineTermination termination = RefineTermination::kNotRun;  // why it stopped
  int iterations = -1;                                         // refinement iterations
  double seconds = -1;  // time spent on this solution (its refinement)
  // Spatial solves (the restart loop): the position part of the pose error
  // (length unit) and the rotation part (rad; 0 for position-only and
  // planar tasks); -1 where the solver does not split the error.
  double position_error = -1, rotation_error = -1;
};

// How a whole solve went (the restart loop fills it; innik::Solver).
struct SolveSummary {
  SolveTermination termination = SolveTermination::kNotRun;
  int starts = 0;    // local runs made
  int rejected = 0;  // converged, distinct solutions the accept predicate refused
};

struct Solutions {
  Eigen::VectorXd pose;             // the target
  std::vector<Solution> solutions;  // k of them
  double seconds = -1;              // wall time of the whole solve
  SolveSummary summary;             // why it stopped, starts, rejections

  int size() const { return static_cast<int>(solutions.size()); }
  int num_converged() const;
  // sqrt(mean seed_error²) over the k solutions: the paper's unrefined figure.
  double rmse_unrefined() const;
  // sqrt(mean error²) over the k solutions after refinement.
  double rmse_refined() const;
};

}  // namespace innik
