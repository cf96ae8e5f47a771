// The solve_near benchmark: how a robot's control loop calls IK. Each
// target is the pose of a configuration q moved by at most max_move per
// joint (within the limits); solve_near(pose, q) must return, first, a
// solution within `within` (largest joint difference) of q, on one thread.
#pragma once

#include <cstdint>
#include <string>

#include "innik/solve/robot_solver.hpp"

namespace innik {

struct NearBenchOptions {
  int targets = 10000;     // >= 1
  double max_move = 0.1;   // rad or m per joint, > 0
  double within = 0.2;     // the first solution counts as near within this, > 0
  std::uint64_t seed = 0;  // the configurations and their moves
  bool is_valid(std::string* why) const;
};

struct NearBenchRow {
  int targets = 0;
  int converged = 0;  // targets whose first solution converged
  int near = 0;       // ... and lies within `within` of q (largest joint difference)
  double share_near = 0;
  double mean_ms = 0, median_ms = 0, p99_ms = 0;  // per solve_near call
  double max_distance = 0;  // largest joint difference of a converged first solution
};

// solve_near(pose, q, 1) on every target, timed one call at a time.
NearBenchRow near_bench(const Solver& solver, const NearBenchOptions& options);

}  // namespace innik
