// Targets uniform over a planar arm's workspace, and the unrefined error of
// a model's seeds per band of target radius.
#include "innik/eval/radius_bands.hpp"

#include <gtest/gtest.h>

#include <memory>

#include "innik/model/model.hpp"
#include "tiny_conditional.hpp"

namespace innik {
namespace {

const PlanarChain& robot() { return innik::testing::tiny_robot(); }
const DataSplits& data() { return innik::testing::tiny_data(); }

// An untrained conditional network: its seeds miss, which the bands only
// have to count and measure.
std::shared_ptr<const IkModel> untrained_model() {
  ModelProvenance provenance;
  provenance.method = "conditional";
  return std::make_shared<const IkModel>(
      std::make_shared<PlanarChain>(robot()), JointPrior::paper(4),
      std::make_shared<ConditionalInn<float>>(innik::testing::tiny_conditional_net()), provenance);
}

TEST(RadiusBands, UniformTargetsStayInTheSupportAndBandsPartition) {
  const RowMatrixXd all = uniform_workspace_targets(robot(), 4000, 1);
  EXPECT_LE(all.rowwise().norm().maxCoeff(), 2.5);
  EXPECT_LT(all.col(0).minCoeff(), -2.0);  // the whole disc
  const RowMatrixXd seen = uniform_workspace_targets(robot(), 4000, 1, &data().train.pose, 10);
  EXPECT_GT(seen.col(0).minCoeff(), -2.0);  // the prior never reaches behind the base
  const RowMatrixXd poses = seen.topRows(300);
  const RadiusBandReport r = radius_band_errors(IkSolver(untrained_model()), poses, 2);
  ASSERT_EQ(r.bands.size(), 3u);
  // Each band holds the targets whose radius lies in it, counted here.
  const Eigen::VectorXd radius = poses.rowwise().norm();
  EXPECT_EQ(r.bands[0].targets, (radius.array() < 1.0).count());
  EXPECT_EQ(r.bands[2].targets, (radius.array() >= 2.0).count());
  EXPECT_EQ(r.bands[0].targets + r.bands[1].targets + r.bands[2].targets, 300);
  EXPECT_EQ(r.overall.count, 600);
  // The bands' squared errors add up to the overall ones.
  double squares = 0;
  for (const RadiusBand& b : r.bands) {
    EXPECT_EQ(b.stats.count, 2 * b.targets);
    if (b.targets > 0) squares += b.stats.count * b.stats.rmse * b.stats.rmse;
  }
  EXPECT_NEAR(squares, 600 * r.overall.rmse * r.overall.rmse, 1e-9 * squares);
  EXPECT_GT(r.overall.rmse, 0.1);  // untrained seeds miss
}

}  // namespace
}  // namespace innik
