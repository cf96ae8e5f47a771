// TRAC-IK's IK benchmark protocol (Beeson & Ames 2015, and the trac_ik
// repository's ik_tests): random configurations uniform within the joint
// limits → forward kinematics → target poses; every solver is seeded from
// the mid-limit configuration and given a timeout; a solve succeeds when the
// full pose error is within the tolerance (and the joints within limits);
// the mean time counts failures (at their full time).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "innik/robot/ik_error.hpp"
#include "innik/robot/kinematics.hpp"
#include "innik/solve/restarts.hpp"

namespace innik {

struct BenchIkOptions {
  int targets = 10000;      // >= 1
  double timeout = 5e-3;    // s per solve, > 0
  double tolerance = 1e-5;  // ‖e‖ (m, rad), > 0
  std::uint64_t seed = 0;   // of the target configurations
  bool is_valid(std::string* why) const;
};

struct BenchIkRow {
  std::string solver;
  int targets = 0;
  int solved = 0;
  double success = 0;  // solved / targets
  double mean_ms = 0, median_ms = 0, p99_ms = 0;
  // Largest position (m) and rotation (rad) error over the solved targets,
  // recomputed here from the robot's pose error.
  double max_position_error = 0, max_rotation_error = 0;
};

// The targets: poses (pose_dim) of configurations uniform within the limits
// ([-π, π] for an unbounded joint), from Rng(seed).
std::vector<Eigen::VectorXd> bench_ik_targets(const Robot& robot, int count, std::uint64_t seed);

// One row: local from the mid-limit seed with random restarts until the
// timeout (restarts = false: the first start only; the local method then
// has the whole timeout to itself only if it loops internally).
BenchIkRow bench_ik_row(const LocalIk& local, const std::string& name,
                        const std::vector<Eigen::VectorXd>& targets, const BenchIkOptions& options,
                        bool restarts = true);

// k distinct solutions per target within a time cap (compare --robot, and
// bench-ik's k = 10 in 1 ms figure): the same targets and seeding.
struct DistinctRow {
  std::string solver;
  int targets = 0, k = 0;
  double success = 0;     // share of targets with at least one solution
  double all_k = 0;       // share of targets with all k found
  double mean_found = 0;  // distinct solutions found per target (of k)
  double median_ms = 0, p99_ms = 0, mean_ms = 0;
  double max_position_error = 0, max_rotation_error = 0;  // over all found
  // Mean over targets with >= 2 solutions of the mean pairwise joint-space
  // distance (rad, Euclidean) between them.
  double diversity = 0;
};

DistinctRow distinct_row(const LocalIk& local, const std::string& name,
                         const std::vector<Eigen::VectorXd>& targets, int k, double time_cap,
                         double tolerance);

}  // namespace innik
