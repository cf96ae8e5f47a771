#include "innik/train/losses.hpp"

#include <gtest/gtest.h>

#include "gradient_checker.hpp"
#include "innik/robot/kinematics.hpp"

namespace innik {
namespace {

using innik::testing::check_gradient;

struct LossProblem {
  PlanarChain arm;
  Inn<double> inn;
  RowMat<double> theta, pose;
  explicit LossProblem(int dof)
      : arm(paper_arm(dof)), inn([dof] {
          InnConfig c;
          c.dim = dof;
          c.blocks = 3;
          c.hidden = 8;
          c.seed = 3;
          return c;
        }()) {
    Rng rng(21);
    for (auto& p : inn.params()) p = 0.2 * rng.normal();
    theta.resize(4, dof);
    for (Eigen::Index i = 0; i < theta.size(); ++i) theta.data()[i] = 0.5 * rng.normal();
    pose = arm.forward_batch(theta);
  }
  // The loss as a function of the parameters, with the cycle term's borrowed
  // latents held at their values under the base parameters (the loss stops
  // their gradient by design).
  double loss(const Eigen::VectorXd& params, const ExPostLossWeights& w) const {
    Inn<double> copy = inn;
    copy.params() = params;
    ExPostLossWorkspace<double> ws;
    ExPostLossWeights rest = w;
    rest.cycle = 0;
    double total = expost_loss<double>(copy, theta, pose, rest, ws, nullptr).total;
    if (w.cycle != 0) {
      const Eigen::Index B = theta.rows();
      const int n = inn.dim();
      Inn<double>::Workspace fw;
      RowMat<double> out(B, n), in(B, n), back(B, n);
      inn.forward(theta, out, fw);
      for (Eigen::Index i = 0; i < B; ++i) {
        in.row(i) << pose.row(i), out.row((i + 1) % B).tail(n - 2);
      }
      copy.inverse(in, back, fw);
      total += w.cycle * (arm.forward_batch(back) - pose).rowwise().squaredNorm().mean();
    }
    return total;
  }
};

TEST(ExPostLoss, PartsMatchDirectComputation) {
  const LossProblem prob(4);
  ExPostLossWeights w;
  w.supervised = 2.0;
  w.latent = 0.5;
  w.reconstruction = 3.0;
  w.log_det = 0.25;
  w.cycle = 1.5;
  ExPostLossWorkspace<double> ws;
  const LossParts parts =
      expost_loss<double>(prob.inn, prob.theta, prob.pose, w, ws, nullptr, &prob.arm);
  Inn<double>::Workspace fw;
  RowMat<double> out(4, 4), rec(4, 4), in(4, 4);
  Eigen::VectorXd ld(4);
  prob.inn.forward(prob.theta, out, fw, ld.data());
  const double ls = (out.leftCols(2) - prob.pose).rowwise().squaredNorm().mean();
  const double lr = out.rightCols(2).rowwise().squaredNorm().mean();
  in << prob.pose, out.rightCols(2);
  prob.inn.inverse(in, rec, fw);
  const double lrec = (rec - prob.theta).rowwise().squaredNorm().mean();
  const double lld = ld.squaredNorm() / 4;
  // Cycle: row i inverts [x_i, z_{i+1 mod B}] and must reach x_i.
  RowMat<double> cyc_in(4, 4), cyc(4, 4);
  for (int i = 0; i < 4; ++i) {
    cyc_in.row(i) << prob.pose.row(i), out.row((i + 1) % 4).tail(2);
  }
  prob.inn.inverse(cyc_in, cyc, fw);
  const double lcyc = (prob.arm.forward_batch(cyc) - prob.pose).rowwise().squaredNorm().mean();
  EXPECT_NEAR(parts.cycle, lcyc, 1e-14);
  EXPECT_GT(lcyc, 1e-4);
  EXPECT_NEAR(parts.supervised, ls, 1e-14);
  EXPECT_NEAR(parts.latent, lr, 1e-14);
  EXPECT_NEAR(parts.reconstruction, lrec, 1e-14);
  EXPECT_NEAR(parts.log_det, lld, 1e-14);
  EXPECT_NEAR(parts.total, 2 * ls + 0.5 * lr + 3 * lrec + 0.25 * lld + 1.5 * lcyc, 1e-13);
  EXPECT_GT(lrec, 1e-4);  // the net is not an exact model: the term is live
}

TEST(ExPostLoss, GradientsMatchCentralDifferences) {
  ExPostLossWeights literal;  // the paper: L_s + L_r
  ExPostLossWeights recon = literal;
  recon.reconstruction = 1.0;
  ExPostLossWeights cycle = literal;
  cycle.cycle = 1.0;
  ExPostLossWeights all = recon;
  all.log_det = 0.7;
  all.cycle = 0.8;
  all.supervised = 1.5;
  all.latent = 0.3;
  for (int dof : {4, 5}) {
    const LossProblem prob(dof);
    for (const ExPostLossWeights& w : {literal, recon, cycle, all}) {
      ExPostLossWorkspace<double> ws;
      Vec<double> grad = Vec<double>::Zero(prob.inn.num_params());
      expost_loss<double>(prob.inn, prob.theta, prob.pose, w, ws, grad.data(), &prob.arm);
      const auto check = check_gradient([&](const Eigen::VectorXd& p) { return prob.loss(p, w); },
                                        prob.inn.params(), grad, 1e-4, 1e-4, 1500);
      EXPECT_LT(check.max_relative_error, 1e-6)
          << "dof " << dof << " rec " << w.reconstruction << " ld " << w.log_det << " cycle "
          << w.cycle << ": " << check.report();
    }
  }
}

TEST(ExPostLoss, CycleThroughLatentsIsTheExactGradient) {
  // With the borrowed latents' gradient passed on, the gradient is that of
  // the loss value itself (what NLopt's line searches assume).
  ExPostLossWeights w;
  w.reconstruction = 0.5;
  w.cycle = 1.2;
  w.cycle_through_latents = true;
  for (int dof : {4, 6}) {
    const LossProblem prob(dof);
    ExPostLossWorkspace<double> ws;
    Vec<double> grad = Vec<double>::Zero(prob.inn.num_params());
    expost_loss<double>(prob.inn, prob.theta, prob.pose, w, ws, grad.data(), &prob.arm);
    const auto value = [&](const Eigen::VectorXd& p) {
      Inn<double> copy = prob.inn;
      copy.params() = p;
      ExPostLossWorkspace<double> wsc;
      return expost_loss<double>(copy, prob.theta, prob.pose, w, wsc, nullptr, &prob.arm).total;
    };
    const auto check = check_gradient(value, prob.inn.params(), grad, 1e-4, 1e-4, 1500);
    EXPECT_LT(check.max_relative_error, 1e-6) << "dof " << dof << ": " << check.report();
    // The stop-gradient recipe differs from it: the flag is live.
    ExPostLossWeights held = w;
    held.cycle_through_latents = false;
    Vec<double> grad_held = Vec<double>::Zero(prob.inn.num_params());
    expost_loss<double>(prob.inn, prob.theta, prob.pose, held, ws, grad_held.data(), &prob.arm);
    EXPECT_GT((grad - grad_held).norm(), 1e-6 * grad.norm());
  }
}

TEST(ExPostLoss, RejectsMismatchedSizes) {
  const LossProblem prob(4);
  ExPostLossWorkspace<double> ws;
  const RowMat<double> bad_pose = RowMat<double>::Zero(3, 2);
  EXPECT_THROW(expost_loss<double>(prob.inn, prob.theta, bad_pose, {}, ws, nullptr),
               std::invalid_argument);
  ExPostLossWeights cycle;
  cycle.cycle = 1;
  EXPECT_THROW(expost_loss<double>(prob.inn, prob.theta, prob.pose, cycle, ws, nullptr),
               std::invalid_argument);
}

}  // namespace
}  // namespace innik
