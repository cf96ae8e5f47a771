// ik_error_stats: the statistics behind every RMSE figure, on errors built
// by hand (targets at known distances from the arm's own poses).
#include "innik/robot/ik_error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "expect_invalid.hpp"
#include "innik/core/random.hpp"
#include "innik/robot/urdf.hpp"

namespace innik {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Two unit links: θ = (0, 0) reaches (2, 0), θ = (π/2, 0) reaches (0, 2).
TEST(IkErrorStats, TwoHandWorkedRows) {
  const PlanarChain arm({1.0, 1.0});
  RowMatrixXd thetas(2, 2), targets(2, 2);
  thetas << 0, 0, kPi / 2, 0;
  targets << 2, 0, 2, 0;  // the first is met, the second missed by √8
  const IkErrorStats s = ik_error_stats(arm, thetas, targets);
  EXPECT_EQ(s.count, 2);
  EXPECT_NEAR(s.rmse, 2.0, 1e-12);                      // sqrt((0 + 8) / 2)
  EXPECT_NEAR(s.rmse_coordinate, std::sqrt(2.0), 1e-12);  // 2 / √2
  ASSERT_EQ(s.rmse_per_coordinate.size(), 2);
  EXPECT_NEAR(s.rmse_per_coordinate[0], std::sqrt(2.0), 1e-12);  // x: sqrt((0 + 4) / 2)
  EXPECT_NEAR(s.rmse_per_coordinate[1], std::sqrt(2.0), 1e-12);  // y: sqrt((0 + 4) / 2)
  EXPECT_NEAR(s.max, std::sqrt(8.0), 1e-12);
}

// 21 rows missing their targets by 0, 0.1, ..., 2.0 in shuffled order and
// random directions: median 1.0, p95 1.9 (position 0.95·20 = 19 of 0..20),
// max 2.0 and RMSE sqrt(28.7 / 21) (Σ i² over i = 0..20 is 2870).
TEST(IkErrorStats, OrderStatisticsOfKnownErrors) {
  const PlanarChain arm = paper_arm(4);
  Rng rng(5);
  const int n = 21;
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = (i * 8) % n;  // 8 is prime to 21: a permutation
  RowMatrixXd thetas(n, 4), targets(n, 2);
  for (int r = 0; r < n; ++r) {
    for (int j = 0; j < 4; ++j) thetas(r, j) = rng.normal();
    const double e = 0.1 * order[r], a = 2 * kPi * rng.uniform();
    const Eigen::VectorXd pose = arm.forward(thetas.row(r).transpose());
    targets(r, 0) = pose[0] + e * std::cos(a);
    targets(r, 1) = pose[1] + e * std::sin(a);
  }
  const IkErrorStats s = ik_error_stats(arm, thetas, targets);
  EXPECT_EQ(s.count, n);
  EXPECT_NEAR(s.median, 1.0, 1e-12);
  EXPECT_NEAR(s.p95, 1.9, 1e-12);
  EXPECT_NEAR(s.max, 2.0, 1e-12);
  EXPECT_NEAR(s.rmse, std::sqrt(28.7 / 21), 1e-12);
  EXPECT_NEAR(s.rmse_coordinate, s.rmse / std::sqrt(2.0), 1e-15);
  // The per-coordinate figures split the same squares.
  EXPECT_NEAR(s.rmse_per_coordinate.squaredNorm(), s.rmse * s.rmse, 1e-12);
}

// On a spatial arm the error is over its pose values, FK's own targets
// give zero, and a pure offset of the position gives that offset.
TEST(IkErrorStats, SpatialArmPoseValues) {
  const auto panda = load_urdf(std::string(INNIK_SOURCE_DIR) + "/robots/panda.urdf");
  RowMatrixXd thetas(2, 7);
  thetas << 0.4, 0.3, -0.2, -1.7, 0.3, 1.9, 0.6,  //
      0.1, -0.5, 0.2, -2.0, -0.1, 1.2, 0.0;
  RowMatrixXd targets(2, panda->pose_dim());
  for (int r = 0; r < 2; ++r) targets.row(r) = panda->forward(thetas.row(r).transpose());
  EXPECT_NEAR(ik_error_stats(*panda, thetas, targets).max, 0.0, 1e-15);
  targets(1, 2) += 0.03;  // 3 cm in z
  const IkErrorStats s = ik_error_stats(*panda, thetas, targets);
  EXPECT_NEAR(s.max, 0.03, 1e-12);
  EXPECT_NEAR(s.median, 0.015, 1e-12);  // of 0 and 0.03: halfway (core/quantile.hpp)
  EXPECT_NEAR(s.rmse, 0.03 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(s.rmse_per_coordinate[2], 0.03 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(s.rmse_per_coordinate[0], 0.0, 1e-15);
}

TEST(IkErrorStats, NoRowsAndWrongSizes) {
  const PlanarChain arm = paper_arm(3);
  const IkErrorStats none = ik_error_stats(arm, RowMatrixXd(0, 3), RowMatrixXd(0, 2));
  EXPECT_EQ(none.count, 0);
  EXPECT_EQ(none.rmse, -1);
  EXPECT_EQ(none.max, -1);
  using innik::testing::expect_invalid;
  expect_invalid([&] { ik_error_stats(arm, RowMatrixXd(2, 4), RowMatrixXd(2, 2)); }, "thetas");
  expect_invalid([&] { ik_error_stats(arm, RowMatrixXd(2, 3), RowMatrixXd(2, 3)); }, "targets");
  expect_invalid([&] { ik_error_stats(arm, RowMatrixXd(2, 3), RowMatrixXd(3, 2)); }, "targets");
}

}  // namespace
}  // namespace innik
