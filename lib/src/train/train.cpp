#include "innik/train/train.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "innik/core/random_streams.hpp"
#include "train/checkpoint.hpp"
#include "train/train_objective.hpp"

namespace innik {
namespace {

using detail::BatchLoss;
using detail::phase_names;
using detail::Progress;
using detail::read_checkpoint;
using detail::run_context;
using detail::TrainLoss;
using detail::validation_loss;
using detail::validation_rmse;
using detail::write_checkpoint;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Restores Eigen's thread count when training returns.
class EigenThreads {
 public:
  explicit EigenThreads(int n) : saved_(Eigen::nbThreads()) { Eigen::setNbThreads(n); }
  ~EigenThreads() { Eigen::setNbThreads(saved_); }

 private:
  int saved_;
};

// The phases are the run's plan, and the run records options.optimizer,
// epochs and nlopt_rounds (checkpoint, model recipe): they must describe the
// phases, NLopt phases being the NLopt rounds and the others the epochs.
void check_plan(const TrainOptions& options, const std::vector<OptimizerPhase>& phases) {
  int rounds = 0, epochs = 0;
  bool nlopt_first = false;
  for (const auto& ph : phases) {
    if (dynamic_cast<const NloptOptimizer*>(ph.optimizer.get())) {
      rounds += ph.epochs;
    } else {
      nlopt_first = nlopt_first || rounds > 0;
      epochs += ph.epochs;
    }
  }
  const TrainOptimizer plan = rounds == 0   ? TrainOptimizer::kAdam
                              : epochs == 0 ? TrainOptimizer::kNlopt
                                            : TrainOptimizer::kAdamThenNlopt;
  if (nlopt_first || options.optimizer != plan) {
    throw std::invalid_argument(
        std::string("optimizer: ") + train_optimizer_name(options.optimizer) +
        ", but the phases are " + phase_names(phases) +
        (nlopt_first ? " (NLopt before other optimisers: no optimizer setting names that)"
                     : " (" + std::string(train_optimizer_name(plan)) + ")"));
  }
  if (epochs > 0 && options.epochs != epochs) {
    throw std::invalid_argument("epochs: " + std::to_string(options.epochs) +
                                ", but the phases other than NLopt run " + std::to_string(epochs) +
                                " epochs: " + phase_names(phases));
  }
  if (rounds > 0 && options.nlopt_rounds != rounds) {
    throw std::invalid_argument("nlopt_rounds: " + std::to_string(options.nlopt_rounds) +
                                ", but the NLopt phases run " + std::to_string(rounds) +
                                " rounds: " + phase_names(phases));
  }
}

// The arguments' checks; returns the phases' total epochs.
int check_run(const Inn<float>& inn, const Robot& robot, const DataSplits& data,
              const TrainOptions& options, const std::vector<OptimizerPhase>& phases) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  const int n = inn.dim(), m = robot.pose_dim();
  if (robot.dof() != n || data.train.theta.cols() != n || data.train.pose.cols() != m) {
    throw std::invalid_argument("data: made for another robot than the INN's (" +
                                std::to_string(data.train.theta.cols()) + " joints, INN has " +
                                std::to_string(n) + ")");
  }
  const Eigen::Index N = data.train.size();
  if (N < options.batch) {
    throw std::invalid_argument("batch: " + std::to_string(options.batch) +
                                " is larger than the training split (" + std::to_string(N) + ")");
  }
  if (phases.empty()) throw std::invalid_argument("phases: no optimiser to run");
  int total_epochs = 0;
  for (const auto& ph : phases) {
    if (!ph.optimizer || ph.epochs < 1) {
      throw std::invalid_argument("phases: every phase needs an optimiser and >= 1 epochs");
    }
    total_epochs += ph.epochs;
  }
  check_plan(options, phases);
  return total_epochs;
}

// Continues from options.resume_from, refusing (with inn as it was) a
// checkpoint of another run.
void resume_run(const TrainOptions& options, Inn<float>& inn,
                const std::vector<OptimizerPhase>& phases, const std::string& context,
                Progress& p) {
  if (options.resume_from.empty()) return;
  nlohmann::json saved;
  Vec<float> before = inn.params();
  read_checkpoint(options.resume_from, inn, phases, p, saved);
  auto refuse = [&](const std::string& what) {
    inn.params() = before;
    throw std::invalid_argument("resume: " + what);
  };
  const std::string saved_context = saved["__context"];
  if (saved_context != context) {
    refuse("the checkpoint belongs to another network or dataset (" + saved_context +
           "; this run: " + context + ")");
  }
  if (saved["__phases"] != phase_names(phases)) {
    refuse("the checkpoint was made with the optimisers " + saved["__phases"].get<std::string>() +
           ", this run has " + phase_names(phases));
  }
  // The position in an epoch only means something with the same batches,
  // and the summary's settings hold for the whole run only when the
  // objective and the optimiser are the same (the epoch count may grow).
  const nlohmann::json now = nlohmann::json::parse(to_json(options));
  for (const char* key : {"batch", "seed", "method", "nlopt", "weights", "bidirectional",
                          "mmd_ramp_steps", "schedule", "adam"}) {
    if (std::string(key) == "nlopt" && options.optimizer == TrainOptimizer::kAdam) continue;
    const nlohmann::json was = saved.value(key, nlohmann::json());
    if (was != now[key]) {
      refuse(std::string("the checkpoint was made with ") + key + " " + was.dump() +
             ", this run has " + now[key].dump());
    }
  }
}

}  // namespace

std::vector<OptimizerPhase> optimizer_phases(const TrainOptions& options, Eigen::Index num_params,
                                             Eigen::Index train_samples) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  std::vector<OptimizerPhase> phases;
  if (options.optimizer != TrainOptimizer::kNlopt) {
    const std::int64_t total_steps =
        std::int64_t{options.epochs} * (train_samples / std::max(1, options.batch));
    phases.push_back({std::make_shared<AdamOptimizer>(num_params, options.adam, options.schedule,
                                                      options.batch, total_steps),
                      options.epochs});
  }
  if (options.optimizer != TrainOptimizer::kAdam) {
    phases.push_back({std::make_shared<NloptOptimizer>(options.nlopt, num_params, options.batch),
                      options.nlopt_rounds});
  }
  return phases;
}

TrainSummary train(Inn<float>& inn, const Robot& robot, const DataSplits& data,
                   const TrainOptions& options) {
  // optimizer_phases checks the options.
  return train(inn, robot, data, options,
               optimizer_phases(options, inn.num_params(), data.train.size()));
}

// Over 80 lines: one epoch loop whose exits share the run's state and closures.
TrainSummary train(Inn<float>& inn, const Robot& robot, const DataSplits& data,
                   const TrainOptions& options, const std::vector<OptimizerPhase>& phases) {
  const int total_epochs = check_run(inn, robot, data, options, phases);
  const int n = inn.dim(), m = robot.pose_dim();
  const Eigen::Index N = data.train.size();
  // The MMD ramp spans the first quarter of the first phase's steps.
  const Eigen::Index batches = N / options.batch;
  const std::int64_t ramp_steps = options.mmd_ramp_steps >= 0
                                      ? options.mmd_ramp_steps
                                      : std::int64_t{phases.front().epochs} * batches / 4;
  EigenThreads threads(1);  // options.threads go to the passes (BatchLoss)
  const auto t0 = Clock::now();
  Progress p;
  const std::string context = run_context(inn, robot, data);
  resume_run(options, inn, phases, context, p);

  const Eigen::Index val_rows =
      std::min<Eigen::Index>(options.validation_samples, data.validation.size());
  const RowMat<float> val_theta = data.validation.theta.topRows(val_rows).cast<float>();
  const RowMat<float> val_pose = data.validation.pose.topRows(val_rows).cast<float>();
  BatchLoss batch_loss(inn, robot, options);
  TrainLoss objective(inn, batch_loss, data, n, m, ramp_steps);
  Vec<float> last_good = inn.params();

  TrainSummary summary;
  summary.initial_val_loss =
      validation_loss(batch_loss, val_theta, val_pose, options.batch, options.seed).total;
  auto last_checkpoint = Clock::now();
  auto save = [&] {
    if (options.checkpoint_path.empty()) return;
    Progress snapshot = p;
    snapshot.seconds_before = p.seconds_before + since(t0);
    write_checkpoint(options.checkpoint_path, inn, phases, snapshot, options, context);
    summary.checkpoint = options.checkpoint_path;
    last_checkpoint = Clock::now();
  };
  auto report = [&](int epoch, double train_loss, double lr, double seconds, std::int64_t samples) {
    EpochReport r;
    r.epoch = epoch;
    r.step = p.step;
    r.train_loss = train_loss;
    r.val_parts = validation_loss(batch_loss, val_theta, val_pose, options.batch, options.seed);
    r.val_loss = r.val_parts.total;
    r.val_rmse = validation_rmse(inn, robot, data, val_rows,
                                 stream_seed(options.seed, StreamDomain::kValidationLatents,
                                             static_cast<std::uint64_t>(p.epoch)),
                                 options.method);
    r.lr = lr;
    r.seconds = p.seconds_before + since(t0);
    r.samples_per_second = double(samples) / std::max(1e-9, seconds);
    r.eta_seconds = seconds * (total_epochs - epoch);
    return r;
  };
  std::string log;  // the NLopt rounds' messages
  auto finish = [&](TrainTermination t, const std::string& message) {
    summary.termination = t;
    summary.message = log.empty() ? message : message.empty() ? log : log + "; " + message;
    summary.history.insert(summary.history.begin(), p.history.begin(), p.history.end());
    summary.seconds = p.seconds_before + since(t0);
    summary.samples_seen = p.samples_seen;
    summary.steps = p.step;
    return summary;
  };

  TrainTermination last = TrainTermination::kEpochsDone;
  int phase_start = 0;
  for (const OptimizerPhase& phase : phases) {
    Optimizer& opt = *phase.optimizer;
    while (p.epoch < phase_start + phase.epochs) {
      EpochControl control;
      control.epoch = p.epoch;
      control.phase_epoch = p.epoch - phase_start;
      control.step = p.step;
      control.seed = options.seed;
      control.stop = options.stop;
      if (options.max_seconds > 0) {
        control.seconds_left = std::max(1e-3, options.max_seconds - since(t0));
      }
      std::int64_t steps_in_epoch = 0;
      if (!options.checkpoint_path.empty()) {
        control.after_step = [&] {
          ++steps_in_epoch;
          if (since(last_checkpoint) < 60 * options.checkpoint_minutes) return;
          // The epoch's steps so far count in the checkpoint's totals.
          const Progress now = p;
          p.step += steps_in_epoch;
          p.samples_seen += steps_in_epoch * options.batch;
          save();
          p = now;
        };
      }
      const auto epoch_start = Clock::now();
      const EpochOutcome out = opt.run_epoch(objective, control);
      p.step += out.steps;
      p.samples_seen += out.samples;
      if (!out.message.empty()) {  // NLopt's every round, Adam's interruptions
        log += (log.empty() ? "" : "; ") + opt.name() + " epoch " +
               std::to_string(control.phase_epoch + 1) + "/" + std::to_string(phase.epochs) + ": " +
               out.message;
      }
      if (out.end == TrainTermination::kNonFinite) {
        inn.params() = last_good;
        return finish(TrainTermination::kNonFinite,
                      "weights reset to the end of the last good epoch. Lower the learning "
                      "rate or enable gradient clipping.");
      }
      if (!out.complete) {
        save();
        // A run cut short by its time budget reports where it got to.
        if (out.end == TrainTermination::kTimeBudget && out.steps > 0) {
          EpochReport r = report(p.epoch + 1, -1, opt.learning_rate_at(p.step), since(epoch_start),
                                 out.samples);
          r.partial = true;
          if (std::isfinite(r.val_loss)) summary.history.push_back(r);
        }
        return finish(out.end, "");
      }
      const EpochReport r = report(p.epoch + 1, out.train_loss, opt.learning_rate_at(p.step),
                                   since(epoch_start), out.samples);
      if (!std::isfinite(r.val_loss) || !inn.params().allFinite()) {
        inn.params() = last_good;
        return finish(TrainTermination::kNonFinite,
                      "the validation loss became non-finite in epoch " + std::to_string(r.epoch) +
                          "; weights reset to the end of the last good epoch. Lower the "
                          "learning rate or enable gradient clipping.");
      }
      p.history.push_back(r);
      ++p.epoch;
      last_good = inn.params();
      last = out.end;
      if (options.on_epoch && !options.on_epoch(r)) {
        save();
        return finish(TrainTermination::kStopped, "stopped by the epoch callback");
      }
      if (options.max_seconds > 0 && since(t0) >= options.max_seconds && p.epoch < total_epochs) {
        save();
        return finish(TrainTermination::kTimeBudget, "time budget reached");
      }
    }
    phase_start += phase.epochs;
  }
  save();
  return finish(last, "");
}

}  // namespace innik
