// A model's unrefined seeds for many targets: (x, y, z) by hand on the
// identity model, the solver's own seeds on any model (refinement off
// whatever the solver's options say, its other options kept), and the
// targets repeated beside them.
#include "innik/eval/seed_samples.hpp"

#include <gtest/gtest.h>

#include <memory>

#include "expect_invalid.hpp"
#include "identity_model.hpp"
#include "innik/core/random.hpp"
#include "innik/nn/conditional_inn.hpp"

namespace innik {
namespace {

using innik::testing::as_float;

RowMatrixXd three_poses() {
  RowMatrixXd poses(3, 2);
  poses << 1.5, 0.2, -0.4, 1.1, 0.3, -0.9;
  return poses;
}

TEST(UnrefinedSeeds, IdentityModelSeedsAreThePoseAndTheDensitysLatent) {
  const auto model = std::make_shared<const IkModel>(
      innik::testing::identity_model(innik::testing::point_density(-0.25)));
  const RowMatrixXd poses = three_poses();
  const RowMatrixXd seeds = unrefined_seeds(IkSolver(model), poses, 2);
  ASSERT_EQ(seeds.rows(), 6);
  ASSERT_EQ(seeds.cols(), 3);
  for (int r = 0; r < 6; ++r) {
    SCOPED_TRACE(r);
    EXPECT_EQ(seeds(r, 0), as_float(poses(r / 2, 0)));
    EXPECT_EQ(seeds(r, 1), as_float(poses(r / 2, 1)));
    EXPECT_NEAR(seeds(r, 2), -0.25, 1e-7);
  }
}

// A conditional network with random weights at temperature 0.3: the rows
// are the solver's seeds, pose by pose, although it would refine them.
TEST(UnrefinedSeeds, AreTheSolversSeedsWithItsTemperature) {
  ConditionalInnConfig c;
  c.dof = 3;
  c.dim = 3;
  c.blocks = 2;
  c.hidden = 8;
  c.seed = 4;
  auto net = std::make_shared<ConditionalInn<float>>(c);
  Rng rng(6);
  for (Eigen::Index i = 0; i < net->params().size(); ++i) {
    net->params()[i] = float(0.1 * rng.normal());
  }
  ModelProvenance provenance;
  provenance.method = "conditional";
  const auto model = std::make_shared<const IkModel>(innik::testing::three_joint_arm(),
                                                     JointPrior::paper(3), net, provenance);
  SolveOptions refining;
  refining.temperature = 0.3;
  refining.seed = 8;
  const RowMatrixXd poses = three_poses();
  const RowMatrixXd seeds = unrefined_seeds(IkSolver(model, refining), poses, 4);
  SolveOptions plain = refining;
  plain.refine_seeds = false;
  const IkSolver oracle(model, plain);
  for (int i = 0; i < 3; ++i) {
    const Solutions s = oracle.solve(poses.row(i).transpose(), 4);
    for (int j = 0; j < 4; ++j) {
      EXPECT_EQ(seeds.row(i * 4 + j).transpose(), s.solutions[j].seed) << i << " " << j;
      EXPECT_EQ(s.solutions[j].joints, s.solutions[j].seed);  // unrefined indeed
    }
  }
  // Another temperature gives other seeds: the option was passed on.
  SolveOptions warm = refining;
  warm.temperature = 1.0;
  EXPECT_GT((unrefined_seeds(IkSolver(model, warm), poses, 4) - seeds).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(RepeatRows, EachPoseKTimesInOrder) {
  RowMatrixXd poses(2, 2);
  poses << 1, 2, 3, 4;
  RowMatrixXd want(6, 2);
  want << 1, 2, 1, 2, 1, 2, 3, 4, 3, 4, 3, 4;
  EXPECT_EQ(repeat_rows(poses, 3), want);
  EXPECT_EQ(repeat_rows(poses, 1), poses);
}

TEST(UnrefinedSeeds, RefusesBadKAndPoses) {
  using innik::testing::expect_invalid;
  const auto model = std::make_shared<const IkModel>(
      innik::testing::identity_model(innik::testing::point_density(0)));
  const IkSolver solver(model);
  expect_invalid([&] { unrefined_seeds(solver, three_poses(), 0); }, "k");
  expect_invalid([&] { unrefined_seeds(solver, RowMatrixXd::Zero(2, 3), 1); }, "poses");
  expect_invalid([&] { repeat_rows(three_poses(), 0); }, "k");
}

}  // namespace
}  // namespace innik
