#include "innik/train/train.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "core/safetensors.hpp"
#include "innik/core/file_error.hpp"
#include "innik/core/random_streams.hpp"
#include "innik/core/thread_pool.hpp"
#include "innik/density/density.hpp"
#include "innik/nn/inn_batch.hpp"
#include "innik/robot/ik_error.hpp"
#include "nn/inn_config_json.hpp"
#include "train/epoch_report_json.hpp"

namespace innik {
namespace {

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

// Where a run stands between epochs; the optimisers keep their own position
// within an epoch (OptimizerState).
struct Progress {
  int epoch = 0;  // epochs done, over all phases
  std::int64_t step = 0;
  std::int64_t samples_seen = 0;
  double seconds_before = 0;  // wall time of earlier sessions
  std::vector<EpochReport> history;
};

// What a run trains: the network's shape and the data. A checkpoint only
// resumes a run with the same context.
std::string run_context(const Inn<float>& inn, const Robot& robot, const DataSplits& data) {
  return nlohmann::json{
      {"inn", detail::inn_config_to_json(inn.config())},
      {"robot", robot.id()},
      {"data",
       {{"train", data.train.size()}, {"validation", data.validation.size()}, {"seed", data.seed}}}}
      .dump();
}

std::string phase_names(const std::vector<OptimizerPhase>& phases) {
  nlohmann::json names = nlohmann::json::array();
  for (const auto& ph : phases) names.push_back({ph.optimizer->name(), ph.epochs});
  return names.dump();
}

void write_checkpoint(const std::string& path, const Inn<float>& inn,
                      const std::vector<OptimizerPhase>& phases, const Progress& p,
                      const TrainOptions& options, const std::string& context) {
  detail::TensorFile f;
  const std::int64_t n = inn.num_params();
  f.tensors["params"] = detail::make_tensor(inn.params().data(), {n});
  for (std::size_t i = 0; i < phases.size(); ++i) {
    const OptimizerState state = phases[i].optimizer->save_state();
    const std::string prefix = "phase" + std::to_string(i) + ".";
    for (const auto& [name, t] : state.tensors) {
      f.tensors[prefix + name] = detail::make_tensor(t.data(), {std::int64_t{t.size()}});
    }
    f.metadata[prefix + "values"] = nlohmann::json(state.values).dump();
  }
  f.metadata["num_params"] = std::to_string(n);
  f.metadata["context"] = context;
  f.metadata["phases"] = phase_names(phases);
  nlohmann::json hist = nlohmann::json::array();
  for (const auto& r : p.history) hist.push_back(detail::report_json(r));
  f.metadata["format"] = "innik-checkpoint";
  f.metadata["format_version"] = "2";
  f.metadata["epoch"] = std::to_string(p.epoch);
  f.metadata["step"] = std::to_string(p.step);
  f.metadata["samples_seen"] = std::to_string(p.samples_seen);
  f.metadata["seconds"] = nlohmann::json(p.seconds_before).dump();
  f.metadata["history"] = hist.dump();
  f.metadata["options"] = to_json(options);
  detail::save_safetensors(path, f);
}

// Reads a checkpoint into inn, the phases' optimisers and p, after parsing
// and checking all of it, so that a bad file leaves them as they were. The
// run's identity (options, context, phases) comes back in saved_options for
// the caller to check; a checkpoint of other phases loads no optimiser state.
void read_checkpoint(const std::string& path, Inn<float>& inn,
                     const std::vector<OptimizerPhase>& phases, Progress& p,
                     nlohmann::json& saved_options) {
  const detail::TensorFile f = detail::load_safetensors(path);
  auto meta = [&](const std::string& key) -> const std::string& {
    auto it = f.metadata.find(key);
    if (it == f.metadata.end()) throw FileError(path, "checkpoint lacks " + key);
    return it->second;
  };
  if (meta("format") != "innik-checkpoint") throw FileError(path, "not an innik checkpoint");
  if (meta("format_version") != "2") {
    throw FileError(path, "checkpoint format version " + meta("format_version") +
                              " is not supported (this build reads 2)");
  }
  const std::int64_t n = inn.num_params();
  try {
    const auto params = detail::read_f32(f, "params", {n}, path);
    Progress q;
    q.epoch = std::stoi(meta("epoch"));
    q.step = std::stoll(meta("step"));
    q.samples_seen = std::stoll(meta("samples_seen"));
    q.seconds_before = nlohmann::json::parse(meta("seconds")).get<double>();
    for (const auto& r : nlohmann::json::parse(meta("history"))) {
      q.history.push_back(detail::report_from_json(r));
    }
    if (q.epoch < 0 || q.step < 0 || q.samples_seen < 0 ||
        static_cast<std::size_t>(q.epoch) != q.history.size()) {
      throw FileError(path, "checkpoint counters are inconsistent (epoch " +
                                std::to_string(q.epoch) + ", step " + std::to_string(q.step) +
                                ", " + std::to_string(q.history.size()) + " history entries)");
    }
    saved_options = nlohmann::json::parse(meta("options"));
    saved_options["__context"] = meta("context");
    saved_options["__phases"] = meta("phases");
    if (meta("phases") != phase_names(phases)) return;  // the caller refuses it
    std::vector<OptimizerState> states(phases.size());
    for (std::size_t i = 0; i < phases.size(); ++i) {
      const std::string prefix = "phase" + std::to_string(i) + ".";
      for (const auto& entry : f.tensors) {
        if (entry.first.rfind(prefix, 0) != 0) continue;
        const auto v = detail::read_f64(f, entry.first, {-1}, path);
        states[i].tensors[entry.first.substr(prefix.size())] =
            Eigen::Map<const Vec<double>>(v.data(), static_cast<Eigen::Index>(v.size()));
      }
      states[i].values =
          nlohmann::json::parse(meta(prefix + "values")).get<std::map<std::string, std::string>>();
    }
    // Each optimiser checks its state before taking any of it.
    for (std::size_t i = 0; i < phases.size(); ++i) {
      try {
        phases[i].optimizer->load_state(states[i]);
      } catch (const std::exception& e) {
        throw FileError(path,
                        "checkpoint state of " + phases[i].optimizer->name() + ": " + e.what());
      }
    }
    std::copy(params.begin(), params.end(), inn.params().data());
    p = std::move(q);
  } catch (const FileError&) {
    throw;
  } catch (const std::exception& e) {
    throw FileError(path, std::string("bad checkpoint: ") + e.what() +
                              " (does it belong to this network size?)");
  }
}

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
                       std::uint64_t noise_seed, double mmd_scale, bool exact, float* grad) {
    if (o_.method == TrainMethod::kExPost) {
      ExPostLossWeights w = o_.weights;
      w.cycle_through_latents = exact;
      return expost_loss<float>(inn_, theta, pose, w, expost_ws_, grad, &robot_);
    }
    const Eigen::Index B = theta.rows();
    const int d = inn_.dim() - static_cast<int>(pose.cols());
    noise_.resize(B, d);
    Rng rng(noise_seed);
    for (Eigen::Index i = 0; i < noise_.size(); ++i) noise_.data()[i] = float(rng.normal());
    const BidirectionalParts b = bidirectional_loss<float>(
        inn_, theta, pose, noise_, o_.bidirectional, mmd_scale, bidirectional_ws_, grad);
    LossParts p;
    p.total = b.total;
    p.supervised = b.forward;
    p.latent = b.latent;
    p.backward = b.backward;
    p.reconstruction = b.reconstruction;
    return p;
  }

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
                          int batch, std::uint64_t seed) {
  LossParts sum;
  const Eigen::Index n = theta.rows();
  for (Eigen::Index start = 0; start < n; start += batch) {
    const Eigen::Index b = std::min<Eigen::Index>(batch, n - start);
    const LossParts p =
        loss(theta.middleRows(start, b), pose.middleRows(start, b),
             stream_seed(seed, StreamDomain::kValidationNoise, static_cast<std::uint64_t>(start)),
             1.0, false, nullptr);
    const double f = double(b) / double(n);
    sum.total += f * p.total;
    sum.supervised += f * p.supervised;
    sum.latent += f * p.latent;
    sum.reconstruction += f * p.reconstruction;
    sum.log_det += f * p.log_det;
    sum.cycle += f * p.cycle;
    sum.backward += f * p.backward;
  }
  return sum;
}

// The paper's metric on the validation split, 1 sample per pose: a Gaussian
// fitted ex post to the latents of (up to) 10^4 training samples.
double validation_rmse(const Inn<float>& inn, const Robot& robot, const DataSplits& data,
                       Eigen::Index rows, std::uint64_t seed, TrainMethod method) {
  const int m = robot.pose_dim(), d = inn.dim() - m;
  const RowMatrixXd poses = data.validation.pose.topRows(rows);
  if (method == TrainMethod::kBidirectional) {  // INN 1's protocol: z ~ N(0, I)
    Rng rng(seed);
    const RowMatrixXd z = StandardNormal(d).sample(rng, static_cast<int>(rows));
    return ik_error_stats(robot, invert_poses(inn, poses, z, 1), poses).rmse;
  }
  const Eigen::Index fit_rows = std::min<Eigen::Index>(10000, data.train.size());
  const RowMatrixXd z_train = forward_inn(inn, data.train.theta.topRows(fit_rows)).rightCols(d);
  if (!z_train.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  const Gaussian q = Gaussian::fit(z_train);
  Rng rng(seed);
  const RowMatrixXd z = q.sample(rng, static_cast<int>(rows));
  return ik_error_stats(robot, invert_poses(inn, poses, z, 1), poses).rmse;
}

}  // namespace

const char* train_method_name(TrainMethod m) {
  switch (m) {
    case TrainMethod::kExPost:
      return "expost";
    case TrainMethod::kBidirectional:
      return "bidirectional";
  }
  return "?";
}

const char* train_optimizer_name(TrainOptimizer o) {
  switch (o) {
    case TrainOptimizer::kAdam:
      return "adam";
    case TrainOptimizer::kNlopt:
      return "nlopt";
    case TrainOptimizer::kAdamThenNlopt:
      return "adam+nlopt";
  }
  return "?";
}

bool TrainOptions::is_valid(std::string* why) const {
  std::ostringstream msg;
  const auto& w = weights;
  if (epochs < 1)
    msg << "epochs: must be >= 1, got " << epochs;
  else if (batch < 1)
    msg << "batch: must be >= 1, got " << batch;
  else if (!(max_seconds >= 0))
    msg << "max_seconds: must be >= 0, got " << max_seconds;
  else if (!(schedule.lr > 0) || !std::isfinite(schedule.lr))
    msg << "lr: must be > 0, got " << schedule.lr;
  else if (threads < 1)
    msg << "threads: must be >= 1, got " << threads;
  else if (validation_samples < 1)
    msg << "validation_samples: must be >= 1, got " << validation_samples;
  else if (!(checkpoint_minutes > 0))
    msg << "checkpoint_minutes: must be > 0, got " << checkpoint_minutes;
  else if (!(w.supervised >= 0 && w.latent >= 0 && w.reconstruction >= 0 && w.log_det >= 0 &&
             w.cycle >= 0) ||
           !std::isfinite(w.supervised + w.latent + w.reconstruction + w.log_det + w.cycle))
    msg << "weights: loss weights must be finite and >= 0";
  else if (std::string adam_why; !adam.is_valid(&adam_why))
    msg << adam_why;
  else if (std::string bi_why; !bidirectional.is_valid(&bi_why))
    msg << bi_why;
  else if (mmd_ramp_steps < -1)
    msg << "mmd_ramp_steps: must be >= -1, got " << mmd_ramp_steps;
  else if (optimizer != TrainOptimizer::kAdam && nlopt_rounds < 1)
    msg << "nlopt_rounds: must be >= 1, got " << nlopt_rounds;
  else if (std::string nl_why; optimizer != TrainOptimizer::kAdam && !nlopt.is_valid(&nl_why))
    msg << nl_why;
  else
    return true;
  if (why) *why = msg.str();
  return false;
}

std::string TrainSummary::brief_report() const {
  std::ostringstream out;
  out << train_termination_name(termination) << " after "
      << (history.empty() ? 0 : history.back().epoch) << " epochs, " << steps << " steps, "
      << samples_seen << " samples, " << seconds << " s";
  if (!history.empty()) {
    out << "; val loss " << history.back().val_loss << ", val RMSE " << history.back().val_rmse;
  }
  if (!message.empty()) out << " (" << message << ")";
  return out.str();
}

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

TrainSummary train(Inn<float>& inn, const Robot& robot, const DataSplits& data,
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
  // The MMD ramp spans the first quarter of the first phase's steps.
  const Eigen::Index batches = N / options.batch;
  const std::int64_t ramp_steps = options.mmd_ramp_steps >= 0
                                      ? options.mmd_ramp_steps
                                      : std::int64_t{phases.front().epochs} * batches / 4;
  EigenThreads threads(1);  // options.threads go to the passes (BatchLoss)
  const auto t0 = Clock::now();
  Progress p;
  const std::string context = run_context(inn, robot, data);
  if (!options.resume_from.empty()) {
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

std::string to_json(const TrainOptions& o) {
  nlohmann::json j = {
      {"method", train_method_name(o.method)},
      {"weights",
       {{"supervised", o.weights.supervised},
        {"latent", o.weights.latent},
        {"reconstruction", o.weights.reconstruction},
        {"log_det", o.weights.log_det},
        {"cycle", o.weights.cycle}}},
      {"epochs", o.epochs},
      {"batch", o.batch},
      {"max_seconds", o.max_seconds},
      {"schedule",
       {{"kind", lr_schedule_name(o.schedule.kind)},
        {"lr", o.schedule.lr},
        {"warmup_steps", o.schedule.warmup_steps},
        {"step_every", o.schedule.step_every},
        {"gamma", o.schedule.gamma},
        {"min_factor", o.schedule.min_factor}}},
      {"adam",
       {{"beta1", o.adam.beta1},
        {"beta2", o.adam.beta2},
        {"epsilon", o.adam.epsilon},
        {"weight_decay", o.adam.weight_decay},
        {"clip_norm", o.adam.clip_norm}}},
      {"bidirectional",
       {{"w_forward", o.bidirectional.w_forward},
        {"w_latent", o.bidirectional.w_latent},
        {"w_backward", o.bidirectional.w_backward},
        {"w_reconstruction", o.bidirectional.w_reconstruction},
        {"latent_widths_sq", o.bidirectional.latent_widths},
        {"backward_widths_sq", o.bidirectional.backward_widths},
        {"estimator", mmd_estimator_name(o.bidirectional.estimator)}}},
      {"mmd_ramp_steps", o.mmd_ramp_steps},
      {"optimizer", train_optimizer_name(o.optimizer)},
      {"nlopt",
       {{"algorithm", nlopt_algorithm_name(o.nlopt.algorithm)},
        {"batch", o.nlopt.batch},
        {"max_evaluations", o.nlopt.max_evaluations},
        {"max_seconds", o.nlopt.max_seconds},
        {"ftol_rel", o.nlopt.ftol_rel},
        {"xtol_rel", o.nlopt.xtol_rel}}},
      {"nlopt_rounds", o.nlopt_rounds},
      {"seed", o.seed},
      {"threads", o.threads},
      {"validation_samples", o.validation_samples},
  };
  return j.dump();
}

std::string to_json(const TrainSummary& s) {
  nlohmann::json hist = nlohmann::json::array();
  for (const auto& r : s.history) hist.push_back(detail::report_json(r));
  nlohmann::json j = {{"history", hist},
                      {"termination", train_termination_name(s.termination)},
                      {"message", s.message},
                      {"seconds", s.seconds},
                      {"samples_seen", s.samples_seen},
                      {"steps", s.steps},
                      {"initial_val_loss", s.initial_val_loss}};
  return j.dump();
}

}  // namespace innik
