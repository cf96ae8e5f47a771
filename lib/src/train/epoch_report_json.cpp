#include "train/epoch_report_json.hpp"

namespace innik::detail {

nlohmann::json report_json(const EpochReport& r) {
  return {{"epoch", r.epoch},
          {"step", r.step},
          {"train_loss", r.train_loss},
          {"val_loss", r.val_loss},
          {"val_rmse", r.val_rmse},
          {"val_supervised", r.val_parts.supervised},
          {"val_latent", r.val_parts.latent},
          {"val_reconstruction", r.val_parts.reconstruction},
          {"val_log_det", r.val_parts.log_det},
          {"val_cycle", r.val_parts.cycle},
          {"val_backward", r.val_parts.backward},
          {"lr", r.lr},
          {"seconds", r.seconds},
          {"samples_per_second", r.samples_per_second},
          {"partial", r.partial}};
}

EpochReport report_from_json(const nlohmann::json& j) {
  EpochReport r;
  r.epoch = j.at("epoch");
  r.step = j.at("step");
  r.train_loss = j.at("train_loss");
  r.val_loss = j.at("val_loss");
  r.val_rmse = j.at("val_rmse");
  r.val_parts.supervised = j.at("val_supervised");
  r.val_parts.latent = j.at("val_latent");
  r.val_parts.reconstruction = j.at("val_reconstruction");
  r.val_parts.log_det = j.at("val_log_det");
  r.val_parts.cycle = j.value("val_cycle", 0.0);
  r.val_parts.backward = j.value("val_backward", 0.0);
  r.val_parts.total = r.val_loss;
  r.lr = j.at("lr");
  r.seconds = j.at("seconds");
  r.samples_per_second = j.at("samples_per_second");
  r.partial = j.value("partial", false);
  return r;
}

}  // namespace innik::detail
