// What the optimisers minimise (a batch's loss for either method, over rows
// of the training set) and the figures each epoch reports on the validation
// split.
#pragma once

#include <cstdint>
#include <memory>

#include "innik/core/thread_pool.hpp"
#include "innik/train/train.hpp"

namespace innik::detail {

// One batch's loss (and gradient when grad is not null) for either method.
// Bidirectional training draws its N(0, I) latents from Rng(noise_seed), a
// stream the caller derives (random_streams.hpp), so runs and resumed runs
// see the same noise.
class BatchLoss {
 public:
  BatchLoss(const Inn<float>& inn, const Robot& robot, const TrainOptions& o)
      : inn_(inn), robot_(robot), o_(o) {
    // --threads: every network pass splits the batch over a pool (Inn's
    // data-parallel passes; reproducible for a given thread count).
    if (o.threads > 1) {
      pool_ = std::make_unique<ThreadPool>(o.threads);
      expost_ws_.forward.pool = expost_ws_.inverse.pool = expost_ws_.cycle.pool = pool_.get();
      bidirectional_ws_.forward.pool = bidirectional_ws_.inverse.pool = pool_.get();
    }
  }
  LossParts operator()(const ConstRowMatRef<float>& theta, const ConstRowMatRef<float>& pose,
                       std::uint64_t noise_seed, double mmd_scale, bool exact, float* grad);

 private:
  const Inn<float>& inn_;
  const Robot& robot_;
  const TrainOptions& o_;
  std::unique_ptr<ThreadPool> pool_;
  ExPostLossWorkspace<float> expost_ws_;
  BidirectionalWorkspace<float> bidirectional_ws_;
  RowMat<float> noise_;
};

// The TrainingObjective the optimisers see: BatchLoss over gathered rows of
// the training set (float copies: the network runs in float).
class TrainLoss final : public TrainingObjective {
 public:
  TrainLoss(Inn<float>& inn, BatchLoss& loss, const DataSplits& data, int n, int m,
            std::int64_t ramp_steps)
      : inn_(inn),
        loss_(loss),
        theta_(data.train.theta.cast<float>()),
        pose_(data.train.pose.cast<float>()),
        n_(n),
        m_(m),
        ramp_steps_(ramp_steps) {}
  Vec<float>& params() override { return inn_.params(); }
  Eigen::Index num_samples() const override { return theta_.rows(); }
  double loss(const std::int64_t* rows, Eigen::Index count, std::uint64_t noise_seed,
              std::int64_t step, bool exact, float* grad) override {
    if (batch_theta_.rows() != count) {
      batch_theta_.resize(count, n_);
      batch_pose_.resize(count, m_);
    }
    for (Eigen::Index r = 0; r < count; ++r) {
      batch_theta_.row(r) = theta_.row(rows[r]);
      batch_pose_.row(r) = pose_.row(rows[r]);
    }
    return loss_(batch_theta_, batch_pose_, noise_seed, mmd_ramp(step, ramp_steps_), exact, grad)
        .total;
  }

 private:
  Inn<float>& inn_;
  BatchLoss& loss_;
  const RowMat<float> theta_, pose_;
  const int n_, m_;
  const std::int64_t ramp_steps_;
  RowMat<float> batch_theta_, batch_pose_;
};

// Mean loss over the validation samples, in batches, at full MMD strength.
LossParts validation_loss(BatchLoss& loss, const RowMat<float>& theta, const RowMat<float>& pose,
                          int batch, std::uint64_t seed);

// The paper's metric on the validation split, 1 sample per pose: a Gaussian
// fitted ex post to the latents of (up to) 10^4 training samples.
double validation_rmse(const Inn<float>& inn, const Robot& robot, const DataSplits& data,
                       Eigen::Index rows, std::uint64_t seed, TrainMethod method);

}  // namespace innik::detail
