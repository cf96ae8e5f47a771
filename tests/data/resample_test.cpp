#include "innik/data/resample.hpp"

#include <gtest/gtest.h>

#include "expect_invalid.hpp"

namespace innik {
namespace {

// 90 % of the rows in one histogram cell, 10 % in another: weights 1 and 9
// give even halves; a cap of 2 gives 0.1·2 / (0.9 + 0.2) = 0.18.
TEST(Resample, InverseDensityEvensOutAndRespectsTheCap) {
  Dataset d;
  d.theta = RowMatrixXd::Zero(10000, 1);
  d.pose = RowMatrixXd::Zero(10000, 2);
  for (int i = 0; i < 1000; ++i) d.pose.row(i) << 1.0, 1.0;
  for (int i = 0; i < 1000; ++i) d.theta(i, 0) = 1;
  ResampleOptions o;
  o.bins = 4;
  EXPECT_NEAR(resample_inverse_density(d, o).theta.mean(), 0.5, 0.02);
  o.cap = 2;
  EXPECT_NEAR(resample_inverse_density(d, o).theta.mean(), 0.2 / 1.1, 0.02);
  o.cap = 0.5;
  innik::testing::expect_invalid([&] { resample_inverse_density(d, o); }, "cap");
}

}  // namespace
}  // namespace innik
