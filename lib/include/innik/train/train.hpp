// Training the INN (paper Sec. 3, Step 1): train() drives optimisers
// (optim.hpp) epoch by epoch: Adam over shuffled minibatches, NLopt over fixed
// chunks of the training set (nlopt_optimizer.hpp), or Adam first and NLopt
// to polish.
//
// The library never prints: progress goes to an epoch callback, which can
// also stop the run. Checkpoints (parameters, optimiser state, position in
// the epoch) are written atomically every few minutes and when the run is
// stopped, so an interrupted run resumes to the same result.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "innik/data/dataset.hpp"
#include "innik/nn/inn.hpp"
#include "innik/train/bidirectional.hpp"
#include "innik/train/losses.hpp"
#include "innik/train/nlopt_optimizer.hpp"
#include "innik/train/optim.hpp"

namespace innik {

// Which recipe: the paper's ex-post recipe and our variants differ only in
// loss weights (losses.hpp), so one method covers them; kBidirectional is
// Ardizzone et al.'s MMD training, the paper's INN 1 (bidirectional.hpp).
enum class TrainMethod { kExPost, kBidirectional };
const char* train_method_name(TrainMethod m);

struct EpochReport {
  int epoch = -1;          // 1-based; a partial last epoch counts
  std::int64_t step = -1;  // optimiser steps so far
  double train_loss = -1;  // mean over the epoch's batches
  double val_loss = -1;    // on the validation split
  double val_rmse = -1;    // Euclidean RMSE, 1 sample per pose: z ~ ex-post
                           // Gaussian (kExPost) or N(0, I) (kBidirectional)
  LossParts val_parts;     // the validation loss's terms
  double lr = -1;          // learning rate at the epoch's end
  double seconds = -1;     // wall time since the run (or resume) began
  double samples_per_second = -1;
  double eta_seconds = -1;  // to the last epoch, at this epoch's speed
  // The epoch was cut short by the time budget: this report, the summary's
  // last, measures the weights it reached (train_loss -1).
  bool partial = false;
};

// kAdam: minibatch Adam for `epochs`; kNlopt: `nlopt_rounds` outer rounds of
// NLopt (`epochs` is not used); kAdamThenNlopt: Adam, then NLopt to polish.
enum class TrainOptimizer { kAdam, kNlopt, kAdamThenNlopt };
const char* train_optimizer_name(TrainOptimizer o);  // "adam", "nlopt", "adam+nlopt"

struct TrainOptions {
  TrainMethod method = TrainMethod::kExPost;
  TrainOptimizer optimizer = TrainOptimizer::kAdam;
  // kNlopt, kAdamThenNlopt: each outer round runs NLopt on one fixed chunk of
  // nlopt.batch training samples (consecutive chunks of one shuffle, wrapping
  // around) and counts as one epoch in the history.
  NloptOptions nlopt;
  int nlopt_rounds = 5;
  ExPostLossWeights weights;               // kExPost; paper: 1, 1, 0, 0
  BidirectionalLossOptions bidirectional;  // kBidirectional
  // Steps over which the MMD terms ramp up (mmd_ramp); -1: the first quarter
  // of training, 0: no ramp.
  std::int64_t mmd_ramp_steps = -1;
  int epochs = 10;             // Adam's; not used by kNlopt
  int batch = 500;             // minibatch size; a short last batch is dropped
  double max_seconds = 0;      // wall-time budget; 0 = none
  LrScheduleOptions schedule;  // lr, warm-up, decay
  AdamOptions adam;
  std::uint64_t seed = 0;                   // minibatch shuffling
  int threads = 1;                          // threads of the data-parallel network passes;
                                            // runs are reproducible for a given count
  std::int64_t validation_samples = 10000;  // of the validation split used
  std::string checkpoint_path;              // empty: no checkpoints
  double checkpoint_minutes = 10;
  std::string resume_from;  // a checkpoint to continue from
  // Called after every epoch; return false to stop (termination kStopped).
  std::function<bool(const EpochReport&)> on_epoch;
  // Polled every batch; when it becomes true the run stops after the batch,
  // writes a checkpoint and returns (termination kStopped). During NLopt it
  // is polled every evaluation and force-stops NLopt (kForcedStop).
  const std::atomic<bool>* stop = nullptr;

  bool is_valid(std::string* why) const;
};

struct TrainSummary {
  std::vector<EpochReport> history;
  TrainTermination termination = TrainTermination::kNotRun;
  std::string message;
  double seconds = -1;
  std::int64_t samples_seen = -1;  // over all sessions, resumed ones included
  std::int64_t steps = -1;
  std::string checkpoint;  // last checkpoint written, if any
  // Validation loss of the weights this session started from (before any
  // step): the baseline that history's val_loss improves on.
  double initial_val_loss = -1;
  std::string brief_report() const;
};

// Trains inn in place on data.train, validating on data.validation. The
// robot must be the one the data was made with. Throws std::invalid_argument
// on invalid options or mismatched data, FileError on an unreadable
// checkpoint to resume from.
TrainSummary train(Inn<float>& inn, const Robot& robot, const DataSplits& data,
                   const TrainOptions& options);

// The phases options.optimizer names: AdamOptimizer for options.epochs,
// NloptOptimizer for options.nlopt_rounds, or both in that order.
std::vector<OptimizerPhase> optimizer_phases(const TrainOptions& options, Eigen::Index num_params,
                                             Eigen::Index train_samples);

// train() with the given optimisers instead of those optimizer_phases
// makes: each phase runs its epochs, in order. The optimisers are driven in
// place (their state is the run's); a checkpoint resumes only with phases of
// the same names and epochs. The run records options.optimizer, epochs and
// nlopt_rounds, so they must describe the phases (std::invalid_argument
// naming the field otherwise): optimizer kAdam when no phase is an
// NloptOptimizer, kNlopt when all are, kAdamThenNlopt when the others come
// first; epochs the epochs of the phases that are not NLopt (any optimiser,
// Adam or the caller's own) and nlopt_rounds those of the NLopt phases.
TrainSummary train(Inn<float>& inn, const Robot& robot, const DataSplits& data,
                   const TrainOptions& options, const std::vector<OptimizerPhase>& phases);

// JSON text of the options (without callbacks) and of a summary, for model
// files and --json output.
std::string to_json(const TrainOptions& options);
std::string to_json(const TrainSummary& summary);

}  // namespace innik
