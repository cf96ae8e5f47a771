// The lookup baseline: seeds from the training data instead of a network.
//
// A k-d tree (nanoflann) over the training poses finds the k training
// samples whose poses lie nearest the target; their joint vectors are the
// seeds, and Ceres refinement (refine.hpp) tightens each, exactly as IkSolver
// refines the INN's seeds. It answers "what does the INN add over a table of
// its own training data?" and returns the same Solutions type.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "innik/data/dataset.hpp"
#include "innik/robot/kinematics.hpp"
#include "innik/robot/prior.hpp"
#include "innik/solve/refine.hpp"
#include "innik/solve/solutions.hpp"

namespace innik {

// The nearest-pose table over a dataset. Owns a copy of the data (pass an
// rvalue to move it in): N·(dof + pose_dim)·8 bytes plus the tree's index
// (4 bytes per sample). Immutable after construction; queries are const and
// thread-safe.
class PoseLookup {
 public:
  // Throws std::invalid_argument naming "data" when it is empty, theta and
  // pose have different row counts, a value is not finite, or it holds 2^32
  // samples or more.
  explicit PoseLookup(Dataset data);
  ~PoseLookup();
  PoseLookup(PoseLookup&&) noexcept;
  PoseLookup& operator=(PoseLookup&&) noexcept;

  // Indices (rows of data().theta) of the k samples whose poses are nearest
  // pose in Euclidean distance, nearest first (ties in unspecified order).
  // Throws std::invalid_argument naming "pose" (size differs from the data's
  // pose columns, or not finite) or "k" (k < 1 or k > size()).
  std::vector<std::int64_t> nearest(const Eigen::VectorXd& pose, int k) const;
  // Their joint vectors, k×dof (rad), nearest first. Same checks.
  RowMatrixXd lookup_seeds(const Eigen::VectorXd& pose, int k) const;

  const Dataset& data() const;
  Eigen::Index size() const { return data().size(); }
  int dof() const { return static_cast<int>(data().theta.cols()); }
  int pose_dim() const { return static_cast<int>(data().pose.cols()); }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct LookupOptions {
  // Tolerance, iterations, backend, seed pull: the same options IkSolver uses,
  // so the two differ only in where seeds come from.
  RefineOptions refine;

  // False, with the reason in *why (when not null), naming the field.
  bool is_valid(std::string* why) const { return refine.is_valid(why); }
};

// Lookup seeds + refinement. Immutable after construction; solve() is const
// and thread-safe. Deterministic: no random draws.
class LookupSolver {
 public:
  // robot: the kinematics to refine with; prior: its limits (if any) bound
  // the refinement as in IkSolver (only the limits are used); train: the
  // table (pose_dim and dof must match the robot's). Throws
  // std::invalid_argument naming "robot" (null), "prior" (dof differs),
  // "train" (sizes differ from the robot's, or as PoseLookup) or the invalid
  // option.
  LookupSolver(std::shared_ptr<const Robot> robot, JointPrior prior, Dataset train,
               LookupOptions options = {});

  // k solutions for pose (pose_dim values), one per nearest training sample:
  // seed = its θ, seed_error = ‖fk(seed) − pose‖, joints/error/converged/
  // iterations from refine(), seconds = that solution's refinement time;
  // Solutions::seconds the whole call (lookup included). A target out of
  // reach is no error: its solutions come back converged = false.
  // Throws std::invalid_argument naming "pose" (wrong size, NaN or infinite)
  // or "k" (k < 1, k > kMaxSolutions or k > the table size).
  Solutions solve(const Eigen::VectorXd& pose, int k) const;

  const Robot& robot() const { return *robot_; }
  const PoseLookup& table() const { return table_; }
  const LookupOptions& options() const { return options_; }

 private:
  std::shared_ptr<const Robot> robot_;
  JointPrior prior_;
  PoseLookup table_;
  LookupOptions options_;
};

}  // namespace innik
