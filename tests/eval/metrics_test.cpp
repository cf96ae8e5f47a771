// evaluate_model, the paper's protocol, on a model whose answers are known
// by hand (identity_model.hpp: θ̂ = (x, y, z)).
#include "innik/eval/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "expect_invalid.hpp"
#include "innik/core/random.hpp"
#include "identity_model.hpp"

namespace innik {
namespace {

using innik::testing::as_float;
using innik::testing::identity_model;

constexpr double kZ = 0.7;  // where the density puts every latent

std::shared_ptr<const LatentDensity> point_density() { return innik::testing::point_density(kZ); }

Dataset test_split(const Robot& robot, int rows) {
  Rng rng(17);
  Dataset d;
  d.theta.resize(rows, 3);
  const JointPrior prior = JointPrior::paper(3);
  for (int i = 0; i < rows; ++i) prior.sample(rng, d.theta.row(i).data());
  d.pose = robot.forward_batch(d.theta);
  return d;
}

// Each row with the latent column set to z (the poses' x, y as joints 1, 2).
RowMatrixXd identity_inverse(const RowMatrixXd& poses, const Eigen::VectorXd& z, int repeat) {
  RowMatrixXd out(poses.rows() * repeat, 3);
  for (Eigen::Index r = 0; r < out.rows(); ++r) {
    out.row(r) << as_float(poses(r / repeat, 0)), as_float(poses(r / repeat, 1)),
        as_float(z[r]);
  }
  return out;
}

TEST(EvaluateModel, IdentityNetworkGivesTheHandWorkedFigures) {
  const IkModel model = identity_model(point_density());
  const Dataset test = test_split(model.robot(), 60);
  EvalOptions o;
  o.samples_per_pose = 3;
  o.max_poses = 40;
  const EvalReport r = evaluate_model(model, test, o);
  EXPECT_EQ(r.test_poses, 40);
  EXPECT_EQ(r.samples_per_pose, 3);
  EXPECT_EQ(r.density, "gaussian");
  const RowMatrixXd poses = test.pose.topRows(40), thetas = test.theta.topRows(40);
  RowMatrixXd targets(120, 2);
  for (int r3 = 0; r3 < 120; ++r3) targets.row(r3) = poses.row(r3 / 3);

  // Own density: θ̂ = (x, y, 0.7) for every sample (σ = 1e-8: within 1e-7).
  const IkErrorStats own = ik_error_stats(
      model.robot(), identity_inverse(poses, Eigen::VectorXd::Constant(120, kZ), 3), targets);
  EXPECT_EQ(r.own_density.count, 120);
  EXPECT_NEAR(r.own_density.rmse, own.rmse, 1e-6);
  EXPECT_NEAR(r.own_density.max, own.max, 1e-6);
  EXPECT_GT(own.rmse, 0.5);  // joint angles set to coordinates miss by far

  // Oracle z: z = g_z(θ) = θ_3, so θ̂ = (x, y, θ_3), one per pose.
  const IkErrorStats oracle =
      ik_error_stats(model.robot(), identity_inverse(poses, thetas.col(2), 1), poses);
  EXPECT_EQ(r.oracle_z.count, 40);
  EXPECT_NEAR(r.oracle_z.rmse, oracle.rmse, 1e-12);
  EXPECT_NEAR(r.oracle_z.median, oracle.median, 1e-12);

  // Forward: g_x(θ) = (θ_1, θ_2) against the pose.
  double squares = 0;
  for (int i = 0; i < 40; ++i) {
    squares += std::pow(as_float(thetas(i, 0)) - poses(i, 0), 2) +
               std::pow(as_float(thetas(i, 1)) - poses(i, 1), 2);
  }
  EXPECT_NEAR(r.forward_rmse, std::sqrt(squares / 40), 1e-12);

  // The latents' moments are θ_3's.
  Eigen::VectorXd z3(40);
  for (int i = 0; i < 40; ++i) z3[i] = as_float(thetas(i, 2));
  ASSERT_EQ(r.latent_mean.size(), 1);
  EXPECT_NEAR(r.latent_mean[0], z3.mean(), 1e-12);
  EXPECT_NEAR(r.latent_std[0], std::sqrt((z3.array() - z3.mean()).square().sum() / 39), 1e-12);
}

// z ~ N(0, 1) instead of the density: against the same figure with latents
// drawn here (another stream, so equal only statistically: 2 000 samples),
// and far from the density's fixed z.
TEST(EvaluateModel, StandardNormalColumnDrawsUnitNormalLatents) {
  const IkModel model = identity_model(point_density());
  const Dataset test = test_split(model.robot(), 200);
  EvalOptions o;
  const EvalReport r = evaluate_model(model, test, o);
  EXPECT_EQ(r.standard_normal.count, 2000);  // the paper's 10 per pose
  Rng rng(23);
  Eigen::VectorXd z(2000);
  for (Eigen::Index i = 0; i < z.size(); ++i) z[i] = rng.normal();
  RowMatrixXd targets(2000, 2);
  for (int i = 0; i < 2000; ++i) targets.row(i) = test.pose.row(i / 10);
  const double want =
      ik_error_stats(model.robot(), identity_inverse(test.pose, z, 10), targets).rmse;
  EXPECT_NEAR(r.standard_normal.rmse, want, 0.03 * want);
  EXPECT_GT(std::abs(r.standard_normal.rmse - r.own_density.rmse), 0.1 * want);
  // The same seed gives the same figures; another seed other draws.
  EXPECT_EQ(evaluate_model(model, test, o).standard_normal.rmse, r.standard_normal.rmse);
  o.seed = 1;
  EXPECT_NE(evaluate_model(model, test, o).standard_normal.rmse, r.standard_normal.rmse);
}

TEST(EvaluateModel, RefusesBadOptionsDataAndConditionalModels) {
  using innik::testing::expect_invalid;
  const IkModel model = identity_model(point_density());
  const Dataset test = test_split(model.robot(), 5);
  EvalOptions o;
  o.samples_per_pose = 0;
  expect_invalid([&] { evaluate_model(model, test, o); }, "samples_per_pose");
  o = {};
  o.max_poses = -1;
  expect_invalid([&] { evaluate_model(model, test, o); }, "max_poses");
  Dataset other = test;
  other.theta = RowMatrixXd::Zero(5, 4);
  expect_invalid([&] { evaluate_model(model, other, {}); }, "test");
  ConditionalInnConfig c;
  c.dof = 3;
  c.dim = 3;
  c.blocks = 1;
  c.hidden = 8;
  const IkModel conditional(innik::testing::three_joint_arm(), JointPrior::paper(3), std::make_shared<ConditionalInn<float>>(c),
                            ModelProvenance{});
  expect_invalid([&] { evaluate_model(conditional, test, {}); }, "model");
}

}  // namespace
}  // namespace innik
