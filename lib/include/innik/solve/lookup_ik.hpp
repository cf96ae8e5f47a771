// Lookup + refinement for any robot, spatial arms included: a table of
// configurations drawn from the robot's prior (uniform within its limits),
// their poses described by Robot::pose_features (for a full-pose spatial
// chain: position and the first two columns of R) in a k-d tree
// (nanoflann). For a target, the nearest rows' θ seed the bounded LM of the
// restart loop (restarts.hpp), so the row it gives in compare and bench-ik
// differs from bounded-lm's only in where the starts come from.
//
// Scaling: the position features (metres) are divided by a length L, the
// rotation columns (unit vectors; ‖Δc‖ ≈ the rotation angle in rad) are
// kept. L defaults to the robot's reach: a joint motion Δθ moves the tip by
// up to about reach·Δθ and turns it by about Δθ, so with L = reach a unit
// of feature distance is about one radian of joint motion in both parts,
// which is what a seed's distance from a solution costs the refinement.
// docs/spatial.md gives the measured effect of other L.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "innik/core/matrix.hpp"
#include "innik/robot/kinematics.hpp"
#include "innik/solve/restarts.hpp"

namespace innik {

struct PoseTableOptions {
  // Configurations in the table, >= 1 (at most 2^32 − 1).
  std::int64_t rows = 100000;
  // L (robot length unit, m), > 0; 0: the robot's reach.
  double length = 0;
  // Seed of the table's configurations.
  std::uint64_t seed = 0;
  // Preferred starts per solve: the nearest starts_per_k·k rows (at most
  // the table's size), >= 1.
  int starts_per_k = 4;

  // False, with the reason in *why (when not null), naming the field.
  bool is_valid(std::string* why) const;
};

// The table. Immutable after construction; queries are const and
// thread-safe.
class PoseTable {
 public:
  // Throws std::invalid_argument naming "robot" (null) or the invalid
  // option field.
  PoseTable(std::shared_ptr<const Robot> robot, const PoseTableOptions& options = {});
  ~PoseTable();
  PoseTable(PoseTable&&) noexcept;
  PoseTable& operator=(PoseTable&&) noexcept;

  // The scaled features of pose (pose_dim values): pose_features, the first
  // min(3, feature dim) values (positions) divided by length().
  Eigen::VectorXd features(const Eigen::VectorXd& pose) const;
  // Rows of the k nearest table entries to pose in the scaled features
  // (Euclidean), nearest first. Throws std::invalid_argument naming "pose"
  // (size, not finite) or "k" (k < 1 or k > size()).
  std::vector<std::int64_t> nearest(const Eigen::VectorXd& pose, int k) const;

  const Robot& robot() const;
  std::int64_t size() const;
  double length() const;
  const PoseTableOptions& options() const;
  // The table: configurations (size × dof) and scaled features
  // (size × pose_feature_dim), row i of one belonging to row i of the other.
  const RowMatrixXd& theta() const;
  const RowMatrixXd& table_features() const;
  // Bytes held: both matrices and the k-d tree (its index and nodes).
  std::size_t memory_bytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The local method "lookup": bounded LM (make_bounded_lm_ik, the same
// settings as "bounded-lm") whose preferred starts are the table's nearest
// rows to the target (starts_per_k·k of them), before the restart loop's
// random starts. Throws as PoseTable and make_bounded_lm_ik.
std::unique_ptr<LocalIk> make_lookup_ik(std::shared_ptr<const Robot> robot, double tolerance,
                                        const PoseTableOptions& options = {},
                                        int max_iterations = 25);
// The same table in front of another local method (e.g. make_refine_ik);
// the table is built for local's robot. Throws std::invalid_argument naming
// "local" (null) or as PoseTable.
std::unique_ptr<LocalIk> make_lookup_ik(std::unique_ptr<LocalIk> local,
                                        const PoseTableOptions& options = {});
// The table of a local method made by make_lookup_ik; null for any other.
const PoseTable* lookup_table(const LocalIk& local);

}  // namespace innik
