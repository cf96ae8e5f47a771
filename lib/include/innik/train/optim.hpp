// Optimisers over the INN's flat parameter vector.
//
// train() drives an Optimizer epoch by epoch over a TrainingObjective (the
// loss on rows of the training set) and keeps everything else: validation,
// history, checkpoints, stop flags and time budgets. AdamOptimizer (below)
// runs shuffled minibatches; NloptOptimizer (nlopt_optimizer.hpp) runs one
// NLopt algorithm per epoch on a fixed chunk. A training run is a sequence of
// phases, each an optimiser with its number of epochs (Adam, then NLopt to
// polish, is two phases).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "innik/nn/nn.hpp"

namespace innik {

class ThreadPool;

// How a training run, or one epoch of it, ended.
enum class TrainTermination {
  kNotRun,      // sentinel: an unfilled summary never passes for a result
  kEpochsDone,  // every epoch ran (Adam's); an epoch ran to its end
  kTimeBudget,  // max_seconds reached
  kStopped,     // stop flag (SIGINT/SIGTERM) or callback asked to stop
  kNonFinite,   // loss or gradient became NaN/inf; last good weights kept
  // NLopt's outcomes (nlopt_optimizer.hpp): the last outer round's, with
  // every round's in the summary's message.
  kConverged,        // NLOPT_SUCCESS or NLOPT_STOPVAL_REACHED (generic success)
  kConvergedFtol,    // NLOPT_FTOL_REACHED
  kConvergedXtol,    // NLOPT_XTOL_REACHED
  kMaxEvaluations,   // NLOPT_MAXEVAL_REACHED: the round's evaluation cap
  kMaxTime,          // NLOPT_MAXTIME_REACHED: the round's time cap
  kRoundoffLimited,  // NLOPT_ROUNDOFF_LIMITED: no progress possible in float precision
  kNoProgress,       // NLOPT_FAILURE after finite evaluations: the algorithm (L-BFGS's
                     // line search, typically) gave up; its best point is kept
  kForcedStop,       // stop flag during NLopt: force_stop, checkpoint written
  kFailure,          // NLopt could not run (invalid arguments, out of memory, the
                     // objective threw, no finite value): the run ends at once
};
const char* train_termination_name(TrainTermination t);

// The loss an optimiser minimises: the training loss at params() over chosen
// rows of the training set. train() implements it for each method.
class TrainingObjective {
 public:
  virtual ~TrainingObjective() = default;
  virtual Vec<float>& params() = 0;
  // Rows of the training set, N.
  virtual Eigen::Index num_samples() const = 0;
  // Mean loss over the `count` training rows listed in rows, at params();
  // when grad is not null, its gradient is added into grad (params().size()
  // values). Random draws of the loss (bidirectional training's latents) come
  // from Rng(noise_seed), a stream of core/random_streams.hpp chosen by the
  // optimiser, so equal calls give equal values. step: the optimiser step
  // over the whole run (for ramps). exact: the gradient of exactly the
  // returned value, without the stop-gradients minibatch recipes use (line
  // searches need it); where a method cannot give one, the same as false.
  virtual double loss(const std::int64_t* rows, Eigen::Index count, std::uint64_t noise_seed,
                      std::int64_t step, bool exact, float* grad) = 0;
};

// Where the run stands when train() hands an epoch to the optimiser.
struct EpochControl {
  int epoch = 0;                            // 0-based over the whole run
  int phase_epoch = 0;                      // 0-based within this optimiser's phase
  std::int64_t step = 0;                    // optimiser steps (NLopt: evaluations) before it
  std::uint64_t seed = 0;                   // the run's seed (shuffles)
  double seconds_left = 0;                  // of the run's time budget; 0 = none
  const std::atomic<bool>* stop = nullptr;  // stop flag, polled every step
  // Called after every step at which the optimiser's state (save_state) is
  // consistent, so that train() can write its periodic checkpoints.
  std::function<void()> after_step;
};

// How an epoch went. complete: it ran to its end (NLopt: the round ended on
// one of its own criteria) and counts in the history; otherwise end says why
// it was cut short (kStopped, kTimeBudget, kForcedStop, kNonFinite,
// kFailure) and the optimiser's state holds where to continue.
struct EpochOutcome {
  bool complete = false;
  TrainTermination end = TrainTermination::kNotRun;
  double train_loss = 0;     // mean minibatch loss (Adam), best chunk loss (NLopt)
  std::int64_t steps = 0;    // optimiser steps (NLopt: evaluations) taken
  std::int64_t samples = 0;  // training rows processed
  std::string message;       // what happened, for the summary
};

// What an optimiser keeps across a checkpoint: named tensors and values.
struct OptimizerState {
  std::map<std::string, Vec<double>> tensors;
  std::map<std::string, std::string> values;
};

class Optimizer {
 public:
  virtual ~Optimizer() = default;
  // "adam", "nlopt:lbfgs", ...: checkpoints only resume with the same names.
  virtual std::string name() const = 0;
  // Runs one epoch (or continues an interrupted one) on objective.params().
  virtual EpochOutcome run_epoch(TrainingObjective& objective, const EpochControl& control) = 0;
  // Learning rate in effect at a step, for reports; 0 where there is none.
  virtual double learning_rate_at(std::int64_t step) const {
    (void)step;
    return 0;
  }
  // Checkpoint state. load_state throws std::invalid_argument, naming what is
  // wrong, for a state this optimiser did not write; it then changes nothing.
  virtual OptimizerState save_state() const = 0;
  virtual void load_state(const OptimizerState& state) = 0;
};

// One phase of a training run: an optimiser and the epochs it runs.
struct OptimizerPhase {
  std::shared_ptr<Optimizer> optimizer;
  int epochs = 0;
};

// Adam (Kingma & Ba 2015) with bias correction; optional decoupled weight
// decay (AdamW, Loshchilov & Hutter 2019) and global gradient-norm clipping.
struct AdamOptions {
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-8;
  double weight_decay = 0.0;  // decoupled: θ ← θ − lr·wd·θ each step
  double clip_norm = 0.0;     // clip ‖g‖₂ to this when > 0
  bool is_valid(std::string* why) const;
};

class Adam {
 public:
  Adam(Eigen::Index num_params, const AdamOptions& options);

  // One step with learning rate lr: params and grad have num_params values.
  // Returns the gradient norm before clipping. With a pool, the update is
  // split into ranges of whole 64-value blocks: every value takes the same
  // path as on one thread, so the result is the same bit for bit.
  double step(float* params, const float* grad, double lr, ThreadPool* pool = nullptr);

  // State for checkpoints: first and second moments and the step count.
  // Kept in double: a float second moment overflows for |g| > 1.8e19.
  Vec<double>& m() { return m_; }
  Vec<double>& v() { return v_; }
  std::int64_t& steps() { return t_; }
  const Vec<double>& m() const { return m_; }
  const Vec<double>& v() const { return v_; }
  std::int64_t steps() const { return t_; }
  const AdamOptions& options() const { return options_; }

 private:
  AdamOptions options_;
  Vec<double> m_, v_;
  std::int64_t t_ = 0;
};

// Learning rate as a function of the step: linear warm-up, then constant,
// step decay (×gamma every step_every steps) or cosine decay to
// lr·min_factor at total_steps.
enum class LrSchedule { kConstant, kStep, kCosine };
struct LrScheduleOptions {
  LrSchedule kind = LrSchedule::kCosine;
  double lr = 1e-3;
  std::int64_t warmup_steps = 0;
  std::int64_t step_every = 0;  // kStep
  double gamma = 0.5;           // kStep
  double min_factor = 0.01;     // kCosine: final lr / lr
};
double learning_rate(const LrScheduleOptions& s, std::int64_t step, std::int64_t total_steps);
const char* lr_schedule_name(LrSchedule s);
LrSchedule lr_schedule_from_name(const std::string& name);  // invalid_argument

// Minibatch Adam as an Optimizer: each epoch is one pass over the training
// set in an order shuffled by (seed, epoch), in batches of `batch` rows (a
// short last batch is dropped), with the learning rate of the schedule at the
// run's step. An epoch stops after any step at which the stop flag is set or
// the time budget is spent, and continues there after load_state.
class AdamOptimizer final : public Optimizer {
 public:
  // total_steps: the steps the schedule decays over (cosine); batch >= 1.
  // Throws std::invalid_argument for invalid Adam options or batch.
  AdamOptimizer(Eigen::Index num_params, const AdamOptions& adam, const LrScheduleOptions& schedule,
                int batch, std::int64_t total_steps);
  std::string name() const override { return "adam"; }
  EpochOutcome run_epoch(TrainingObjective& objective, const EpochControl& control) override;
  double learning_rate_at(std::int64_t step) const override;
  OptimizerState save_state() const override;
  void load_state(const OptimizerState& state) override;
  const Adam& adam() const { return adam_; }
  // Threads of Adam's update (Adam::step); null: the calling thread.
  void set_pool(ThreadPool* pool) { pool_ = pool; }

 private:
  Adam adam_;
  LrScheduleOptions schedule_;
  int batch_;
  std::int64_t total_steps_;
  // Position within the current epoch.
  std::int64_t next_batch_ = 0;
  double loss_sum_ = 0;
  std::vector<std::int64_t> order_;
  Vec<float> grad_;
  ThreadPool* pool_ = nullptr;
};

}  // namespace innik
