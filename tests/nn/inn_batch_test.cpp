// The batched passes over double data: the same rows as the network's own
// float passes, each pose repeated for its latents, chunk boundaries
// invisible, and the inverse undone by the forward pass.
#include "innik/nn/inn_batch.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "expect_invalid.hpp"
#include "innik/core/random.hpp"

namespace innik {
namespace {

// Random weights: no block is the identity.
Inn<float> random_inn(int dim) {
  InnConfig c;
  c.dim = dim;
  c.blocks = 3;
  c.hidden = 16;
  c.seed = 2;
  Inn<float> inn(c);
  Rng rng(4);
  for (auto& p : inn.params()) p = float(0.2 * rng.normal());
  return inn;
}

RowMatrixXd normal_rows(Rng& rng, Eigen::Index rows, Eigen::Index cols) {
  RowMatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = rng.normal();
  return m;
}

// One row through the network's own float pass.
Eigen::RowVectorXd direct(const Inn<float>& inn, const Eigen::RowVectorXd& row, bool inverse) {
  const RowMat<float> in = row.cast<float>();
  RowMat<float> out(1, inn.dim());
  Inn<float>::Workspace ws;
  if (inverse) {
    inn.inverse(in, out, ws);
  } else {
    inn.forward(in, out, ws);
  }
  return out.cast<double>();
}

// Three poses with two latents each: row i·2 + j inverts [pose_i, z_ij].
TEST(InnBatch, InvertPosesRepeatsEachPoseForItsLatents) {
  const Inn<float> inn = random_inn(4);
  Rng rng(1);
  const RowMatrixXd poses = normal_rows(rng, 3, 2), z = normal_rows(rng, 6, 2);
  const RowMatrixXd out = invert_poses(inn, poses, z, 2);
  ASSERT_EQ(out.rows(), 6);
  ASSERT_EQ(out.cols(), 4);
  for (int r = 0; r < 6; ++r) {
    Eigen::RowVectorXd in(4);
    in << poses.row(r / 2), z.row(r);
    EXPECT_LT((out.row(r) - direct(inn, in, true)).cwiseAbs().maxCoeff(), 1e-5) << r;
  }
  // The two latents of a pose give different joint vectors.
  EXPECT_GT((out.row(0) - out.row(1)).norm(), 1e-2);
}

// The forward pass undoes the inverse: [pose_i, z_ij] again, to float
// precision; across the 4096-row chunks as within them.
TEST(InnBatch, ForwardUndoesInvertAcrossChunks) {
  const Inn<float> inn = random_inn(5);
  Rng rng(3);
  const int S = 3;
  const RowMatrixXd poses = normal_rows(rng, 1500, 2), z = normal_rows(rng, 4500, 3);
  const RowMatrixXd thetas = invert_poses(inn, poses, z, S);
  const RowMatrixXd back = forward_inn(inn, thetas);
  ASSERT_EQ(back.rows(), 4500);
  double worst = 0;
  for (Eigen::Index r = 0; r < back.rows(); ++r) {
    worst = std::max(worst, (back.row(r).head(2) - poses.row(r / S)).cwiseAbs().maxCoeff());
    worst = std::max(worst, (back.row(r).tail(3) - z.row(r)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-4);
  // The rows on either side of the first chunk boundary are the direct ones.
  for (const Eigen::Index r : {4095, 4096, 4499}) {
    EXPECT_LT((back.row(r) - direct(inn, thetas.row(r), false)).cwiseAbs().maxCoeff(), 1e-5) << r;
    Eigen::RowVectorXd in(5);
    in << poses.row(r / S), z.row(r);
    EXPECT_LT((thetas.row(r) - direct(inn, in, true)).cwiseAbs().maxCoeff(), 1e-5) << r;
  }
}

TEST(InnBatch, RefusesLatentsAndJointsOfTheWrongSize) {
  const Inn<float> inn = random_inn(4);
  const RowMatrixXd poses = RowMatrixXd::Zero(3, 2);
  using innik::testing::expect_invalid;
  expect_invalid([&] { invert_poses(inn, poses, RowMatrixXd::Zero(5, 2), 2); }, "z");
  expect_invalid([&] { invert_poses(inn, poses, RowMatrixXd::Zero(6, 3), 2); }, "z");
  expect_invalid([&] { invert_poses(inn, poses, RowMatrixXd::Zero(0, 2), 0); }, "z");
  expect_invalid([&] { forward_inn(inn, RowMatrixXd::Zero(2, 3)); }, "thetas");
  EXPECT_EQ(forward_inn(inn, RowMatrixXd::Zero(0, 4)).rows(), 0);
}

}  // namespace
}  // namespace innik
