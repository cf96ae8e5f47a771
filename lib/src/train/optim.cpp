#include "innik/train/optim.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "innik/core/random_streams.hpp"
#include "innik/core/thread_pool.hpp"

namespace innik {

bool AdamOptions::is_valid(std::string* why) const {
  std::ostringstream msg;
  if (!(beta1 >= 0 && beta1 < 1))
    msg << "beta1: must be in [0, 1), got " << beta1;
  else if (!(beta2 >= 0 && beta2 < 1))
    msg << "beta2: must be in [0, 1), got " << beta2;
  else if (!(epsilon > 0))
    msg << "epsilon: must be > 0, got " << epsilon;
  else if (!(weight_decay >= 0))
    msg << "weight_decay: must be >= 0, got " << weight_decay;
  else if (!(clip_norm >= 0))
    msg << "clip_norm: must be >= 0, got " << clip_norm;
  else
    return true;
  if (why) *why = msg.str();
  return false;
}

Adam::Adam(Eigen::Index num_params, const AdamOptions& options)
    : options_(options), m_(Vec<double>::Zero(num_params)), v_(Vec<double>::Zero(num_params)) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
}

double Adam::step(float* params, const float* grad, double lr, ThreadPool* pool) {
  const Eigen::Index n = m_.size();
  const Eigen::Map<const Vec<float>> g(grad, n);
  // In double: ‖g‖² of a float gradient can overflow float.
  const double norm = std::sqrt(g.cast<double>().squaredNorm());
  double scale = 1.0;
  if (options_.clip_norm > 0 && norm > options_.clip_norm) scale = options_.clip_norm / norm;
  ++t_;
  const double b1 = options_.beta1, b2 = options_.beta2;
  // Bias corrections folded into the step size (Kingma & Ba, Sec. 2).
  const double c1 = 1 - std::pow(b1, double(t_));
  const double c2 = 1 - std::pow(b2, double(t_));
  const double alpha = lr * std::sqrt(c2) / c1;
  const double eps = options_.epsilon * std::sqrt(c2);
  auto update = [&](Eigen::Index i0, Eigen::Index len) {
    Eigen::Map<Vec<float>> p(params + i0, len);
    const auto gi = g.segment(i0, len).cast<double>();
    auto m = m_.segment(i0, len), v = v_.segment(i0, len);
    m = b1 * m + ((1 - b1) * scale) * gi;
    v = b2 * v + ((1 - b2) * scale * scale) * gi.cwiseAbs2();
    if (options_.weight_decay > 0) p *= float(1 - lr * options_.weight_decay);
    p.array() -= (alpha * m.array() / (v.array().sqrt() + eps)).cast<float>();
  };
  if (!pool || pool->size() < 2) {
    update(0, n);
    return norm;
  }
  // Range boundaries on whole 64-value blocks keep each value's path (the
  // vectorised body or the array's tail) what it is on one thread.
  const Eigen::Index blocks = (n + 63) / 64;
  auto part = [&](int t) {
    const Eigen::Index i0 = 64 * (blocks * t / pool->size());
    const Eigen::Index i1 = std::min(n, 64 * (blocks * (t + 1) / pool->size()));
    if (i1 > i0) update(i0, i1 - i0);
  };
  pool->run(part);
  return norm;
}

double learning_rate(const LrScheduleOptions& s, std::int64_t step, std::int64_t total_steps) {
  if (s.warmup_steps > 0 && step < s.warmup_steps) {
    return s.lr * double(step + 1) / double(s.warmup_steps);
  }
  switch (s.kind) {
    case LrSchedule::kConstant:
      return s.lr;
    case LrSchedule::kStep:
      if (s.step_every <= 0) return s.lr;
      return s.lr * std::pow(s.gamma, double((step - s.warmup_steps) / s.step_every));
    case LrSchedule::kCosine: {
      const double span = double(std::max<std::int64_t>(1, total_steps - s.warmup_steps));
      const double progress = std::min(1.0, double(step - s.warmup_steps) / span);
      return s.lr * (s.min_factor + (1 - s.min_factor) * 0.5 * (1 + std::cos(M_PI * progress)));
    }
  }
  return s.lr;
}

const char* lr_schedule_name(LrSchedule s) {
  switch (s) {
    case LrSchedule::kConstant:
      return "constant";
    case LrSchedule::kStep:
      return "step";
    case LrSchedule::kCosine:
      return "cosine";
  }
  return "?";
}

const char* train_termination_name(TrainTermination t) {
  switch (t) {
    case TrainTermination::kNotRun:
      return "not-run";
    case TrainTermination::kEpochsDone:
      return "epochs-done";
    case TrainTermination::kTimeBudget:
      return "time-budget";
    case TrainTermination::kStopped:
      return "stopped";
    case TrainTermination::kNonFinite:
      return "non-finite";
    case TrainTermination::kConverged:
      return "converged";
    case TrainTermination::kConvergedFtol:
      return "converged-ftol";
    case TrainTermination::kConvergedXtol:
      return "converged-xtol";
    case TrainTermination::kMaxEvaluations:
      return "max-evaluations";
    case TrainTermination::kMaxTime:
      return "max-time";
    case TrainTermination::kRoundoffLimited:
      return "roundoff-limited";
    case TrainTermination::kNoProgress:
      return "no-progress";
    case TrainTermination::kForcedStop:
      return "forced-stop";
    case TrainTermination::kFailure:
      return "failure";
  }
  return "?";
}

LrSchedule lr_schedule_from_name(const std::string& name) {
  if (name == "constant") return LrSchedule::kConstant;
  if (name == "step") return LrSchedule::kStep;
  if (name == "cosine") return LrSchedule::kCosine;
  throw std::invalid_argument("schedule: unknown '" + name +
                              "' (expected constant, step or cosine)");
}

namespace {

std::int64_t parse_count(const OptimizerState& s, const char* key) {
  const auto it = s.values.find(key);
  if (it == s.values.end()) throw std::invalid_argument(std::string("adam state: lacks ") + key);
  std::size_t used = 0;
  const long long v = std::stoll(it->second, &used);
  if (used != it->second.size() || v < 0) {
    throw std::invalid_argument(std::string("adam state: ") + key +
                                " is not a count: " + it->second);
  }
  return v;
}

}  // namespace

AdamOptimizer::AdamOptimizer(Eigen::Index num_params, const AdamOptions& adam,
                             const LrScheduleOptions& schedule, int batch, std::int64_t total_steps)
    : adam_(num_params, adam),
      schedule_(schedule),
      batch_(batch),
      total_steps_(total_steps),
      grad_(num_params) {
  if (batch < 1) throw std::invalid_argument("batch: must be >= 1, got " + std::to_string(batch));
}

double AdamOptimizer::learning_rate_at(std::int64_t step) const {
  return learning_rate(schedule_, step, total_steps_);
}

EpochOutcome AdamOptimizer::run_epoch(TrainingObjective& objective, const EpochControl& c) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const Eigen::Index N = objective.num_samples();
  const std::int64_t batches = N / batch_;
  EpochOutcome out;
  if (batches < 1) {
    throw std::invalid_argument("batch: " + std::to_string(batch_) +
                                " is larger than the training split (" + std::to_string(N) + ")");
  }
  // The epoch's order depends only on (seed, epoch): an interrupted epoch
  // continues on the same batches.
  order_.resize(static_cast<std::size_t>(N));
  std::iota(order_.begin(), order_.end(), 0);
  Rng order_rng(
      stream_seed(c.seed, StreamDomain::kAdamShuffle, static_cast<std::uint64_t>(c.epoch)));
  shuffle(order_rng, order_.data(), N);
  std::int64_t step = c.step;
  while (next_batch_ < batches) {
    grad_.setZero();
    const double loss = objective.loss(
        &order_[next_batch_ * batch_], batch_,
        stream_seed(c.seed, StreamDomain::kAdamNoise, static_cast<std::uint64_t>(step)), step,
        false, grad_.data());
    if (!std::isfinite(loss) || !grad_.allFinite()) {
      out.end = TrainTermination::kNonFinite;
      out.message = "loss or gradient became non-finite at step " + std::to_string(step) +
                    " (loss " + std::to_string(loss) + ")";
      return out;
    }
    adam_.step(objective.params().data(), grad_.data(), learning_rate_at(step), pool_);
    ++step;
    ++next_batch_;
    loss_sum_ += loss;
    ++out.steps;
    out.samples += batch_;
    const bool stop = c.stop && c.stop->load();
    const bool out_of_time =
        c.seconds_left > 0 &&
        std::chrono::duration<double>(Clock::now() - t0).count() >= c.seconds_left;
    if (stop || out_of_time) {
      out.end = stop ? TrainTermination::kStopped : TrainTermination::kTimeBudget;
      out.message = stop ? "stop requested" : "time budget reached";
      return out;
    }
    if (c.after_step && next_batch_ < batches) c.after_step();
  }
  out.complete = true;
  out.end = TrainTermination::kEpochsDone;
  out.train_loss = loss_sum_ / double(batches);
  next_batch_ = 0;
  loss_sum_ = 0;
  return out;
}

OptimizerState AdamOptimizer::save_state() const {
  OptimizerState s;
  s.tensors["m"] = adam_.m();
  s.tensors["v"] = adam_.v();
  s.values["steps"] = std::to_string(adam_.steps());
  s.values["next_batch"] = std::to_string(next_batch_);
  std::ostringstream sum;
  sum.precision(17);
  sum << loss_sum_;
  s.values["loss_sum"] = sum.str();
  return s;
}

void AdamOptimizer::load_state(const OptimizerState& s) {
  const Eigen::Index n = adam_.m().size();
  for (const char* key : {"m", "v"}) {
    const auto it = s.tensors.find(key);
    if (it == s.tensors.end() || it->second.size() != n) {
      throw std::invalid_argument(
          std::string("adam state: tensor ") + key +
          (it == s.tensors.end() ? " is missing"
                                 : " has the wrong size (" + std::to_string(it->second.size()) +
                                       ", expected " + std::to_string(n) + ")"));
    }
  }
  const std::int64_t steps = parse_count(s, "steps");
  const std::int64_t next = parse_count(s, "next_batch");
  const auto sum = s.values.find("loss_sum");
  if (sum == s.values.end()) throw std::invalid_argument("adam state: lacks loss_sum");
  std::size_t used = 0;
  const double loss_sum = std::stod(sum->second, &used);
  if (used != sum->second.size() || !std::isfinite(loss_sum)) {
    throw std::invalid_argument("adam state: loss_sum is not a finite number: " + sum->second);
  }
  adam_.m() = s.tensors.at("m");
  adam_.v() = s.tensors.at("v");
  adam_.steps() = steps;
  next_batch_ = next;
  loss_sum_ = loss_sum;
}

}  // namespace innik
