// Training the conditional INN (issue 16) by maximum likelihood of θ given
// the pose: minibatch Adam (optim.hpp) over the NLL (conditional_loss.hpp),
// with train()'s progress reports, time budget, stop flag and checkpoints.
#pragma once

#include "innik/data/dataset.hpp"
#include "innik/data/resample.hpp"
#include "innik/nn/conditional_inn.hpp"
#include "innik/train/train.hpp"

namespace innik {

struct ConditionalTrainOptions {
  // SoftFlow: θ += N(0, s²) with s ~ U(0, softflow_max) per sample, s /
  // softflow_max given to the subnets (needs a softflow network); 0 = off.
  double softflow_max = 0;
  // Train on data.train resampled ∝ 1/p̂(x) (resample.hpp).
  bool resample = false;
  ResampleOptions resample_options;
  // Train each epoch on new rows (fresh_training_rows below) instead of
  // cycling data.train, which still sets the size and, through
  // fit_condition_normalization, the conditions' scale. Not with resample.
  bool fresh_data = false;
  bool is_valid(std::string* why) const;
};

// Fresh data: epoch `epoch`'s training rows, θ ~ data.prior and their poses,
// as many as data.train holds, from stream (seed, kFreshData, epoch); the
// same rows whatever the thread count (generate_dataset's fixed chunks).
Dataset fresh_training_rows(const Robot& robot, const DataSplits& data, std::uint64_t seed,
                            int epoch, int threads);

// Sets net's condition normalisation to the mean and std of the pose
// features over train (the SoftFlow level, if any, keeps mean 0, std 1).
void fit_condition_normalization(ConditionalInn<float>& net, const Robot& robot,
                                 const Dataset& train);

// Trains net in place. Uses of options: epochs, batch, max_seconds,
// schedule, adam, seed, threads, validation_samples, checkpoint_path,
// checkpoint_minutes, resume_from, on_epoch, stop (the optimiser is Adam;
// method, weights and NLopt settings are not used). threads split each
// batch's passes over a pool: the weights are the same, bit for bit, for
// any thread count (conditional_loss.hpp). History entries report
// val_loss = validation NLL, val_parts.latent / log_det its terms, val_rmse
// the unrefined RMSE of one τ = 1 sample per validation pose. Throws
// std::invalid_argument on invalid options or data of another robot.
TrainSummary train_conditional(ConditionalInn<float>& net, const Robot& robot,
                               const DataSplits& data, const TrainOptions& options,
                               const ConditionalTrainOptions& conditional);

std::string to_json(const ConditionalTrainOptions& options);

}  // namespace innik
