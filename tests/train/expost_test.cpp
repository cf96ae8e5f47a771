#include "innik/train/expost.hpp"

#include <gtest/gtest.h>

#include "expect_invalid.hpp"

namespace innik {
namespace {

using innik::testing::expect_invalid;

TEST(DensitySpec, ParsesNamesAndComponentCounts) {
  EXPECT_EQ(parse_density_spec("gaussian").kind, DensityKind::kGaussian);
  const ExPostDensitySpec gmm = parse_density_spec("gmm:5");
  EXPECT_EQ(gmm.kind, DensityKind::kGaussianMixture);
  EXPECT_EQ(gmm.components, 5);
  EXPECT_EQ(density_spec_name(gmm), "gmm:5");
  const ExPostDensitySpec cond = parse_density_spec("conditional-gmm");
  EXPECT_EQ(cond.kind, DensityKind::kConditionalGaussianMixture);
  EXPECT_EQ(cond.components, 0);
  EXPECT_EQ(density_spec_name(cond), "conditional-gmm");
  for (const char* bad : {"gmm:0", "gmm:65", "gmm:", "gmm:x", "gaussian:2", "gmmm", ""}) {
    SCOPED_TRACE(bad);
    expect_invalid([&] { parse_density_spec(bad); }, "density");
  }
}

}  // namespace
}  // namespace innik
