// Lookup + refinement over pose features (solve/lookup_ik.hpp): the table
// holds the prior's configurations and their scaled features, the k-d tree
// finds the truly nearest rows (checked against brute force over features
// recomputed here from forward kinematics), a table pose is solved exactly
// from its own row, the k solutions are distinct and exact, and bad input
// is refused.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "innik/eval/bench_ik.hpp"
#include "innik/robot/urdf.hpp"
#include "innik/solve/lookup_ik.hpp"
#include "innik/solve/model_free.hpp"

namespace innik {
namespace {

std::shared_ptr<const SpatialChain> panda() {
  return load_urdf(std::string(INNIK_SOURCE_DIR) + "/robots/panda.urdf");
}

PoseTableOptions small_table(std::int64_t rows = 3000) {
  PoseTableOptions o;
  o.rows = rows;
  return o;
}

// Features of theta recomputed here: FK, the robot's pose features, the
// first three (metres) divided by length.
Eigen::VectorXd features_of(const Robot& robot, const Eigen::VectorXd& theta, double length) {
  const Eigen::VectorXd pose = robot.forward(theta);
  Eigen::VectorXd f(robot.pose_feature_dim());
  robot.pose_features(pose.data(), f.data());
  for (int i = 0; i < std::min(3, static_cast<int>(f.size())); ++i) f[i] /= length;
  return f;
}

// Squared distances from the query's features to every row's, sorted.
std::vector<double> brute_force(const Robot& robot, const PoseTable& table,
                                const Eigen::VectorXd& pose) {
  Eigen::VectorXd q(robot.pose_feature_dim());
  robot.pose_features(pose.data(), q.data());
  for (int i = 0; i < std::min(3, static_cast<int>(q.size())); ++i) q[i] /= table.length();
  std::vector<double> d;
  for (Eigen::Index r = 0; r < table.theta().rows(); ++r) {
    const Eigen::VectorXd f = features_of(robot, table.theta().row(r).transpose(), table.length());
    d.push_back((f - q).squaredNorm());
  }
  std::sort(d.begin(), d.end());
  return d;
}

void expect_nearest_is_nearest(const Robot& robot, const PoseTable& table,
                               const std::vector<Eigen::VectorXd>& targets) {
  const int k = 6;
  for (const Eigen::VectorXd& target : targets) {
    const std::vector<double> truth = brute_force(robot, table, target);
    const std::vector<std::int64_t> rows = table.nearest(target, k);
    ASSERT_EQ(rows.size(), static_cast<std::size_t>(k));
    Eigen::VectorXd q(robot.pose_feature_dim());
    robot.pose_features(target.data(), q.data());
    for (int i = 0; i < std::min(3, static_cast<int>(q.size())); ++i) q[i] /= table.length();
    for (int i = 0; i < k; ++i) {
      const Eigen::VectorXd f =
          features_of(robot, table.theta().row(rows[i]).transpose(), table.length());
      // The i-th row returned is at the i-th smallest distance of all rows.
      EXPECT_NEAR((f - q).squaredNorm(), truth[static_cast<std::size_t>(i)], 1e-12) << i;
    }
  }
}

TEST(PoseTable, NearestRowsAreTheBruteForceNearestOnPanda) {
  const auto arm = panda();
  const PoseTable table(arm, small_table());
  EXPECT_EQ(table.length(), arm->reach());
  expect_nearest_is_nearest(*arm, table, bench_ik_targets(*arm, 25, 7));
}

// A planar arm without limits: the default features (the position), the
// table drawn from one turn per joint.
TEST(PoseTable, NearestRowsAreTheBruteForceNearestOnAPlanarArm) {
  const auto arm = std::make_shared<PlanarChain>(paper_arm(4));
  const PoseTable table(arm, small_table(2000));
  for (Eigen::Index r = 0; r < table.theta().rows(); ++r) {
    ASSERT_LE(table.theta().row(r).cwiseAbs().maxCoeff(), 3.14159265358979323846);
  }
  std::vector<Eigen::VectorXd> targets;
  for (double x : {0.3, 1.1, 2.2}) targets.push_back(Eigen::Vector2d(x, 0.4));
  expect_nearest_is_nearest(*arm, table, targets);
}

TEST(PoseTable, RowsLieWithinTheLimitsAndTheirFeaturesAreTheirPoses) {
  const auto arm = panda();
  PoseTableOptions o = small_table(500);
  o.length = 0.5;
  const PoseTable table(arm, o);
  EXPECT_EQ(table.length(), 0.5);
  ASSERT_EQ(table.size(), 500);
  ASSERT_EQ(table.table_features().cols(), 9);
  for (Eigen::Index r = 0; r < table.size(); ++r) {
    const Eigen::VectorXd theta = table.theta().row(r).transpose();
    ASSERT_TRUE(within_robot_limits(*arm, theta.data()));
    const Eigen::VectorXd f = features_of(*arm, theta, 0.5);
    ASSERT_LE((table.table_features().row(r).transpose() - f).cwiseAbs().maxCoeff(), 1e-15);
  }
  // The memory the CLI reports holds at least both matrices.
  EXPECT_GE(table.memory_bytes(), 500u * (7 + 9) * sizeof(double));
}

TEST(PoseTable, SameSeedSameTableOtherSeedAnother) {
  const auto arm = panda();
  PoseTableOptions o = small_table(50);
  const PoseTable a(arm, o), b(arm, o);
  o.seed = 1;
  const PoseTable c(arm, o);
  EXPECT_EQ(a.theta(), b.theta());
  EXPECT_GT((a.theta() - c.theta()).cwiseAbs().maxCoeff(), 0.1);
}

// A target that is a table pose: its own row is the nearest (distance 0),
// the first start, and the solution, exact.
TEST(LookupIk, ATablePoseIsSolvedFromItsOwnRow) {
  const auto arm = panda();
  const auto local = make_lookup_ik(arm, 1e-6, small_table());
  const PoseTable& table = *lookup_table(*local);
  RestartOptions o;
  o.k = 1;
  o.time_cap = 1;
  for (std::int64_t row : {17, 1234, 2999}) {
    const Eigen::VectorXd theta = table.theta().row(row).transpose();
    const Eigen::VectorXd target = arm->forward(theta);
    EXPECT_EQ(table.nearest(target, 1).front(), row);
    const Solutions s = solve_with_restarts(*local, target, o);
    ASSERT_EQ(s.size(), 1);
    const Solution& x = s.solutions.front();
    EXPECT_TRUE(x.converged);
    EXPECT_EQ(x.seed, theta);
    EXPECT_LE((x.joints - theta).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LE(x.error, 1e-12);
    EXPECT_EQ(x.iterations, 0);
  }
}

// k distinct solutions of random targets (not table poses): each exact by
// FK recomputed here, within the limits, pairwise distinct; the first
// start is the nearest table row.
TEST(LookupIk, GivesKDistinctExactSolutions) {
  const auto arm = panda();
  const auto local = make_model_free_ik("lookup", arm, 1e-6, 1.0, small_table(20000));
  ASSERT_NE(lookup_table(*local), nullptr);
  EXPECT_EQ(local->name(), "lookup");
  RestartOptions o;
  o.k = 5;
  o.time_cap = 0.2;
  o.tolerance = 1e-6;
  int full = 0;
  const auto targets = bench_ik_targets(*arm, 20, 3);
  for (const Eigen::VectorXd& target : targets) {
    const Solutions s = solve_with_restarts(*local, target, o);
    const std::vector<Eigen::VectorXd> starts = local->preferred_starts(target.data(), o.k);
    ASSERT_EQ(starts.size(), 20u);  // starts_per_k · k
    EXPECT_EQ(
        starts.front(),
        lookup_table(*local)->theta().row(lookup_table(*local)->nearest(target, 1)[0]).transpose());
    full += s.num_converged() == o.k;
    for (std::size_t i = 0; i < s.solutions.size(); ++i) {
      const Solution& x = s.solutions[i];
      if (!x.converged) continue;
      double p = 0, r = 0;
      split_pose_error(*arm, x.joints.data(), target.data(), &p, &r);
      EXPECT_LE(std::hypot(p, r), 1e-6);
      EXPECT_TRUE(within_robot_limits(*arm, x.joints.data()));
      for (std::size_t j = 0; j < i; ++j) {
        EXPECT_GT((x.joints - s.solutions[j].joints).cwiseAbs().maxCoeff(), o.distinct);
      }
    }
  }
  EXPECT_GE(full, 18);
}

TEST(LookupIk, BadInputIsRefused) {
  const auto arm = panda();
  const std::shared_ptr<const Robot> none;
  EXPECT_THROW(PoseTable{none}, std::invalid_argument);
  auto bad = [&](PoseTableOptions o, const char* field) {
    try {
      PoseTable table(arm, o);
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  PoseTableOptions o = small_table(10);
  o.rows = 0;
  bad(o, "rows");
  o = small_table(10);
  o.length = -1;
  bad(o, "length");
  o.length = std::numeric_limits<double>::quiet_NaN();
  bad(o, "length");
  o.length = std::numeric_limits<double>::infinity();
  bad(o, "length");
  o = small_table(10);
  o.starts_per_k = 0;
  bad(o, "starts_per_k");

  const PoseTable table(arm, small_table(10));
  const Eigen::VectorXd good = arm->forward(mid_limits(*arm));
  EXPECT_THROW(table.nearest(good, 0), std::invalid_argument);
  EXPECT_THROW(table.nearest(good, 11), std::invalid_argument);
  EXPECT_THROW(table.nearest(Eigen::VectorXd::Zero(3), 1), std::invalid_argument);
  Eigen::VectorXd nan = good;
  nan[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(table.nearest(nan, 1), std::invalid_argument);
  EXPECT_THROW(make_lookup_ik(std::unique_ptr<LocalIk>{}, small_table(10)), std::invalid_argument);
  EXPECT_THROW(make_lookup_ik(arm, 0.0, small_table(10)), std::invalid_argument);
  EXPECT_EQ(lookup_table(*make_model_free_ik("bounded-lm", arm, 1e-6, 1.0)), nullptr);
}

}  // namespace
}  // namespace innik
