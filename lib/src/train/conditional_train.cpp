#include "innik/train/conditional_train.hpp"

#include <chrono>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "core/safetensors.hpp"
#include "innik/core/file_error.hpp"
#include "innik/core/random_streams.hpp"
#include "innik/core/thread_pool.hpp"
#include "innik/nn/conditional_sampling.hpp"
#include "innik/robot/ik_error.hpp"
#include "innik/train/conditional_loss.hpp"
#include "train/epoch_report_json.hpp"

namespace innik {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// NLL over gathered training rows: θ padded with N(0, pad_std²) noise and,
// with SoftFlow, perturbed by N(0, s²); both drawn from the stream the
// optimiser names (a domain's stream seed), so a resumed run sees the same
// noise. The passes split each batch over `pool` (conditional_loss.hpp).
class ConditionalObjective final : public TrainingObjective {
 public:
  ConditionalObjective(ConditionalInn<float>& net, const Robot& robot, const Dataset& set,
                       double softflow_max, ThreadPool* pool)
      : net_(net), robot_(robot), softflow_max_(softflow_max) {
    set_rows(set);
    ws_.pool = pool;
  }
  // Trains on `set` from now on (fresh data: a new draw each epoch).
  void set_rows(const Dataset& set) {
    theta_ = set.theta.cast<float>();
    fill_conditions(net_, robot_, set.pose.data(), set.size(), 0.0f, cond_);
  }
  Vec<float>& params() override { return net_.params(); }
  Eigen::Index num_samples() const override { return theta_.rows(); }
  double loss(const std::int64_t* rows, Eigen::Index count, std::uint64_t stream, std::int64_t,
              bool, float* grad) override {
    return parts(rows, count, stream, softflow_max_, grad).total;
  }
  ConditionalLossParts parts(const std::int64_t* rows, Eigen::Index count, std::uint64_t stream,
                             double softflow_max, float* grad) {
    const int n = net_.dim(), dof = net_.dof(), c = net_.cond_dim();
    batch_theta_.resize(count, n);
    batch_cond_.resize(count, c);
    Rng rng(stream);
    const float pad = static_cast<float>(net_.config().pad_std);
    for (Eigen::Index r = 0; r < count; ++r) {
      const Eigen::Index i = rows ? rows[r] : r;
      batch_theta_.row(r).head(dof) = theta_.row(i);
      for (int j = dof; j < n; ++j) batch_theta_(r, j) = pad * float(rng.normal());
      batch_cond_.row(r) = cond_.row(i);
      if (softflow_max > 0) {
        const double u = rng.uniform();
        for (int j = 0; j < dof; ++j) batch_theta_(r, j) += float(u * softflow_max * rng.normal());
        batch_cond_(r, c - 1) = float(u);
      }
    }
    return conditional_nll<float>(net_, batch_theta_, batch_cond_, ws_, grad);
  }

 private:
  ConditionalInn<float>& net_;
  const Robot& robot_;
  RowMat<float> theta_, cond_;
  const double softflow_max_;
  RowMat<float> batch_theta_, batch_cond_;
  ConditionalLossWorkspace<float> ws_;
};

std::string run_context(const ConditionalInn<float>& net, const Robot& robot,
                        const DataSplits& data, const TrainOptions& o,
                        const ConditionalTrainOptions& c) {
  const ConditionalInnConfig& k = net.config();
  return nlohmann::json{{"net",
                         {k.dof, k.dim, k.cond_dim, k.softflow, k.blocks, k.hidden, k.hidden_layers,
                          k.clamp, k.pad_std, k.seed}},
                        {"robot", robot.id()},
                        {"data", {data.train.size(), data.validation.size(), data.seed}},
                        {"batch", o.batch},
                        {"epochs", o.epochs},
                        {"seed", o.seed},
                        {"conditional", nlohmann::json::parse(to_json(c))}}
      .dump();
}

struct Progress {
  int epoch = 0;
  std::int64_t step = 0, samples = 0;
  double seconds_before = 0;
  nlohmann::json history = nlohmann::json::array();
};

void write_checkpoint(const std::string& path, const ConditionalInn<float>& net,
                      const Optimizer& opt, const Progress& p, const std::string& context) {
  detail::TensorFile f;
  f.tensors["params"] = detail::make_tensor(net.params().data(), {net.num_params()});
  const OptimizerState s = opt.save_state();
  for (const auto& [name, t] : s.tensors) {
    f.tensors["opt." + name] = detail::make_tensor(t.data(), {std::int64_t{t.size()}});
  }
  f.metadata["format"] = "innik-conditional-checkpoint";
  f.metadata["context"] = context;
  f.metadata["optimizer"] = nlohmann::json(s.values).dump();
  f.metadata["progress"] = nlohmann::json{
      {"epoch", p.epoch},
      {"step", p.step},
      {"samples", p.samples},
      {"seconds", p.seconds_before},
      {"history", p.history}}.dump();
  detail::save_safetensors(path, f);
}

// Loads params, optimiser state and progress, or throws (FileError for a
// bad file, invalid_argument naming "resume" for another run's checkpoint)
// leaving everything as it was.
void read_checkpoint(const std::string& path, ConditionalInn<float>& net, Optimizer& opt,
                     Progress& p, const std::string& context) {
  const detail::TensorFile f = detail::load_safetensors(path);
  auto meta = [&](const char* key) -> const std::string& {
    const auto it = f.metadata.find(key);
    if (it == f.metadata.end()) throw FileError(path, std::string("checkpoint lacks ") + key);
    return it->second;
  };
  if (meta("format") != "innik-conditional-checkpoint") {
    throw FileError(path, "not a conditional-INN checkpoint");
  }
  if (meta("context") != context) {
    throw std::invalid_argument(
        "resume: the checkpoint belongs to another network, dataset or "
        "recipe (" +
        meta("context") + "; this run: " + context + ")");
  }
  try {
    const auto params = detail::read_f32(f, "params", {net.num_params()}, path);
    OptimizerState s;
    for (const auto& entry : f.tensors) {
      if (entry.first.rfind("opt.", 0) != 0) continue;
      const auto v = detail::read_f64(f, entry.first, {-1}, path);
      s.tensors[entry.first.substr(4)] =
          Eigen::Map<const Vec<double>>(v.data(), static_cast<Eigen::Index>(v.size()));
    }
    s.values = nlohmann::json::parse(meta("optimizer")).get<std::map<std::string, std::string>>();
    const auto j = nlohmann::json::parse(meta("progress"));
    Progress q;
    q.epoch = j.at("epoch");
    q.step = j.at("step");
    q.samples = j.at("samples");
    q.seconds_before = j.at("seconds");
    q.history = j.at("history");
    opt.load_state(s);
    std::copy(params.begin(), params.end(), net.params().data());
    p = std::move(q);
  } catch (const FileError&) {
    throw;
  } catch (const std::exception& e) {
    throw FileError(path, std::string("bad checkpoint: ") + e.what());
  }
}

}  // namespace

bool ConditionalTrainOptions::is_valid(std::string* why) const {
  std::ostringstream msg;
  if (!(softflow_max >= 0) || !std::isfinite(softflow_max)) {
    msg << "softflow_max: must be finite and >= 0, got " << softflow_max;
  } else if (std::string r; resample && !resample_options.is_valid(&r)) {
    msg << r;
  } else if (fresh_data && resample) {
    msg << "fresh_data: cannot be combined with resample (fresh rows come from the prior)";
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

std::string to_json(const ConditionalTrainOptions& o) {
  return nlohmann::json{{"softflow_max", o.softflow_max},
                        {"fresh_data", o.fresh_data},
                        {"resample", o.resample},
                        {"resample_cap", o.resample_options.cap},
                        {"resample_bins", o.resample_options.bins}}
      .dump();
}

// A dataset generated from stream (seed, kFreshData, epoch): its one
// validation and one test row go unused.
Dataset fresh_training_rows(const Robot& robot, const DataSplits& data, std::uint64_t seed,
                            int epoch, int threads) {
  DatasetOptions d;
  d.samples = data.train.size() + 2;
  d.validation = d.test = 1;
  d.seed = stream_seed(seed, StreamDomain::kFreshData, static_cast<std::uint64_t>(epoch));
  d.threads = threads;
  return generate_dataset(robot, data.prior, d).train;
}

void fit_condition_normalization(ConditionalInn<float>& net, const Robot& robot,
                                 const Dataset& train) {
  const int f = robot.pose_feature_dim();
  if (train.size() < 2) throw std::invalid_argument("train: needs at least 2 rows");
  RowMatrixXd feats(train.size(), f);
  for (Eigen::Index i = 0; i < train.size(); ++i) {
    robot.pose_features(train.pose.row(i).data(), feats.row(i).data());
  }
  const ColumnStats s = column_stats(feats);
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(net.cond_dim());
  Eigen::VectorXd std = Eigen::VectorXd::Ones(net.cond_dim());
  mean.head(f) = s.mean;
  std.head(f) = s.std.cwiseMax(1e-9);
  net.set_normalization(mean, std);
}

// The loop mirrors train()'s (train.cpp): epochs of AdamOptimizer, a report
// after each, checkpoints every checkpoint_minutes and when cut short. One
// function over 80 lines, as train(): the closures share the run's state.
TrainSummary train_conditional(ConditionalInn<float>& net, const Robot& robot,
                               const DataSplits& data, const TrainOptions& o,
                               const ConditionalTrainOptions& c) {
  std::string why;
  if (!o.is_valid(&why) || !c.is_valid(&why)) throw std::invalid_argument(why);
  if (data.train.theta.cols() != net.dof() || data.train.pose.cols() != robot.pose_dim() ||
      robot.dof() != net.dof()) {
    throw std::invalid_argument("data: made for another robot than the network's");
  }
  if ((c.softflow_max > 0) != net.config().softflow) {
    throw std::invalid_argument("softflow_max: the network " +
                                std::string(net.config().softflow ? "needs" : "has no") +
                                " SoftFlow condition");
  }
  if (data.train.size() < o.batch) throw std::invalid_argument("batch: larger than the data");
  const Dataset train_set =
      c.resample ? resample_inverse_density(data.train, c.resample_options) : data.train;
  const Eigen::Index val_rows =
      std::min<Eigen::Index>(o.validation_samples, data.validation.size());
  Dataset val{data.validation.theta.topRows(val_rows), data.validation.pose.topRows(val_rows)};
  const std::int64_t total_steps = std::int64_t{o.epochs} * (train_set.size() / o.batch);
  AdamOptimizer opt(net.num_params(), o.adam, o.schedule, o.batch, total_steps);
  // --threads: one pool splits every pass of training and validation and
  // Adam's update.
  std::unique_ptr<ThreadPool> pool;
  if (o.threads > 1) pool = std::make_unique<ThreadPool>(o.threads);
  opt.set_pool(pool.get());
  ConditionalObjective objective(net, robot, train_set, c.softflow_max, pool.get());
  ConditionalObjective val_objective(net, robot, val, 0.0, pool.get());
  const std::string context = run_context(net, robot, data, o, c);
  Progress p;
  if (!o.resume_from.empty()) read_checkpoint(o.resume_from, net, opt, p, context);

  TrainSummary summary;
  const auto t0 = Clock::now();
  auto last_checkpoint = t0;
  auto validate = [&] {
    return val_objective.parts(nullptr, val_rows,
                               stream_seed(o.seed, StreamDomain::kValidationNoise), 0, nullptr);
  };
  summary.initial_val_loss = validate().total;
  auto save = [&](const Progress& at) {
    if (o.checkpoint_path.empty()) return;
    Progress snap = at;
    snap.seconds_before += since(t0);
    write_checkpoint(o.checkpoint_path, net, opt, snap, context);
    summary.checkpoint = o.checkpoint_path;
    last_checkpoint = Clock::now();
  };
  auto report = [&](double train_loss, double epoch_seconds, std::int64_t samples) {
    EpochReport r;
    r.epoch = p.epoch + 1;
    r.step = p.step;
    r.train_loss = train_loss;
    const ConditionalLossParts v = validate();
    r.val_loss = r.val_parts.total = v.total;
    r.val_parts.latent = v.latent;
    r.val_parts.log_det = v.log_det;
    const RowMatrixXd thetas = sample_conditional_rows(
        net, robot, val.pose, 1.0,
        stream_seed(o.seed, StreamDomain::kValidationLatents, std::uint64_t(p.epoch)));
    r.val_rmse = ik_error_stats(robot, thetas, val.pose).rmse;
    r.lr = opt.learning_rate_at(p.step);
    r.seconds = p.seconds_before + since(t0);
    r.samples_per_second = double(samples) / std::max(1e-9, epoch_seconds);
    r.eta_seconds = epoch_seconds * (o.epochs - r.epoch);
    return r;
  };
  auto finish = [&](TrainTermination t, const std::string& message) {
    summary.termination = t;
    summary.message = message;
    std::vector<EpochReport> earlier;
    for (const auto& j : p.history) earlier.push_back(detail::report_from_json(j));
    summary.history.insert(summary.history.begin(), earlier.begin(), earlier.end());
    summary.seconds = p.seconds_before + since(t0);
    summary.samples_seen = p.samples;
    summary.steps = p.step;
    return summary;
  };
  Vec<float> last_good = net.params();
  while (p.epoch < o.epochs) {
    if (c.fresh_data) {
      objective.set_rows(fresh_training_rows(robot, data, o.seed, p.epoch, o.threads));
    }
    EpochControl control;
    control.epoch = control.phase_epoch = p.epoch;
    control.step = p.step;
    control.seed = o.seed;
    control.stop = o.stop;
    if (o.max_seconds > 0) control.seconds_left = std::max(1e-3, o.max_seconds - since(t0));
    std::int64_t steps_in_epoch = 0;
    control.after_step = [&] {
      ++steps_in_epoch;
      if (o.checkpoint_path.empty() || since(last_checkpoint) < 60 * o.checkpoint_minutes) return;
      Progress now = p;
      now.step += steps_in_epoch;
      now.samples += steps_in_epoch * o.batch;
      save(now);
    };
    const auto epoch_start = Clock::now();
    const EpochOutcome out = opt.run_epoch(objective, control);
    p.step += out.steps;
    p.samples += out.samples;
    if (out.end == TrainTermination::kNonFinite) {
      net.params() = last_good;
      return finish(out.end, out.message + "; weights reset to the last good epoch");
    }
    if (!out.complete) {
      save(p);
      if (out.end == TrainTermination::kTimeBudget && out.steps > 0) {
        EpochReport r = report(-1, since(epoch_start), out.samples);
        r.partial = true;
        if (std::isfinite(r.val_loss)) summary.history.push_back(r);
      }
      return finish(out.end, out.message);
    }
    const EpochReport r = report(out.train_loss, since(epoch_start), out.samples);
    if (!std::isfinite(r.val_loss) || !net.params().allFinite()) {
      net.params() = last_good;
      return finish(TrainTermination::kNonFinite, "validation NLL became non-finite");
    }
    p.history.push_back(detail::report_json(r));
    ++p.epoch;
    last_good = net.params();
    if (o.on_epoch && !o.on_epoch(r)) {
      save(p);
      return finish(TrainTermination::kStopped, "stopped by the epoch callback");
    }
    if (o.max_seconds > 0 && since(t0) >= o.max_seconds && p.epoch < o.epochs) {
      save(p);
      return finish(TrainTermination::kTimeBudget, "time budget reached");
    }
  }
  save(p);
  return finish(TrainTermination::kEpochsDone, "");
}

}  // namespace innik
