// TRAC-IK's benchmark protocol on a handful of Panda targets.
#include "innik/eval/bench_ik.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "innik/robot/urdf.hpp"
#include "innik/solve/model_free.hpp"

namespace innik {
namespace {

// bench_ik_row on a handful of targets: the row's fields are consistent.
TEST(BenchIk, RowIsConsistent) {
  const std::shared_ptr<const SpatialChain> arm =
      load_urdf(std::string(INNIK_SOURCE_DIR) + "/robots/panda.urdf");
  BenchIkOptions o;
  o.targets = 30;
  const auto targets = bench_ik_targets(*arm, o.targets, 1);
  ASSERT_EQ(targets.size(), 30u);
  const auto local = make_model_free_ik("bounded-lm", arm, o.tolerance, o.timeout);
  const BenchIkRow row = bench_ik_row(*local, "bounded-lm", targets, o);
  EXPECT_EQ(row.targets, 30);
  EXPECT_DOUBLE_EQ(row.success, row.solved / 30.0);
  EXPECT_GE(row.solved, 29);
  EXPECT_GT(row.mean_ms, 0);
  EXPECT_LE(row.median_ms, row.p99_ms);
  EXPECT_LE(std::hypot(row.max_position_error, row.max_rotation_error), o.tolerance);
}

}  // namespace
}  // namespace innik
