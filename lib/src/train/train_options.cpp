// TrainOptions: the method and optimiser names, the options' checks and
// their JSON text (model files record it as the recipe).
#include <cmath>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "innik/train/train.hpp"

namespace innik {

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

}  // namespace innik
