#include <cstdio>
#include <iostream>

#include "common.hpp"
#include "innik/model/model.hpp"
#include "innik/nn/conditional_sampling.hpp"
#include "innik/train/conditional_train.hpp"
#include "train_conditional.hpp"

namespace innik::cli {

// Over 80 lines: run_train's steps for the conditional network (config,
// normalisation, progress lines, training, ending, the file).
void run_train_conditional(const TrainArgs& a, std::shared_ptr<const Robot> robot,
                           const JointPrior& prior, TrainOptions o, const DataSplits& data,
                           const nlohmann::json& dataset) {
  if (o.optimizer != TrainOptimizer::kAdam) {
    throw std::invalid_argument("--optimizer: the conditional INN trains with adam only");
  }
  ConditionalInnConfig config;
  config.dof = robot->dof();
  config.dim = conditional_width(config.dof);
  config.softflow = a.softflow > 0;
  config.cond_dim = robot->pose_feature_dim() + (config.softflow ? 1 : 0);
  config.blocks = a.blocks;
  config.hidden = a.hidden;
  config.hidden_layers = a.hidden_layers;
  config.clamp = a.clamp;
  config.pad_std = a.pad_std;
  config.seed = a.seed;
  std::string why;
  if (!config.is_valid(&why)) throw std::invalid_argument(why);
  ConditionalTrainOptions c;
  c.softflow_max = a.softflow;
  c.resample = a.resample;
  c.fresh_data = a.fresh_data;
  c.resample_options.cap = a.resample_cap;
  c.resample_options.seed = a.seed;
  if (c.fresh_data && c.resample) {
    throw std::invalid_argument("--fresh-data: cannot be combined with --resample");
  }
  if (!c.is_valid(&why)) throw std::invalid_argument("--resample-cap: " + why);

  auto net = std::make_shared<ConditionalInn<float>>(config);
  fit_condition_normalization(*net, *robot, data.train);
  if (!a.quiet) {
    std::fprintf(stderr,
                 "training conditional on %s: width %d, %lld parameters, %lld training samples%s, "
                 "%d epochs\n",
                 robot->id().c_str(), config.dim, static_cast<long long>(net->num_params()),
                 static_cast<long long>(data.train.size()),
                 c.resample     ? " (resampled by 1/density)"
                 : c.fresh_data ? " (fresh from the prior every epoch)"
                                : "",
                 o.epochs);
  }
  o.on_epoch = [&](const EpochReport& r) {
    if (!a.quiet) {
      std::fprintf(stderr,
                   "epoch %3d/%d  NLL %.4f  val NLL %.4f  val RMSE %.4f  lr %.2e  %.0f samples/s  "
                   "%.0fs  ETA %.0fs\n",
                   r.epoch, o.epochs, r.train_loss, r.val_loss, r.val_rmse, r.lr,
                   r.samples_per_second, r.seconds, r.eta_seconds);
    }
    return true;
  };
  install_interrupt_handlers();
  o.stop = &interrupted();
  const TrainSummary summary = train_conditional(*net, *robot, data, o, c);
  restore_interrupt_handlers();
  const bool stopped = summary.termination == TrainTermination::kStopped;
  if (stopped || summary.termination == TrainTermination::kNonFinite) {
    std::fprintf(stderr, "innik: training %s: %s\n", train_termination_name(summary.termination),
                 summary.brief_report().c_str());
    if (!summary.checkpoint.empty()) {
      std::fprintf(stderr, "innik: checkpoint %s; continue with --resume %s\n",
                   summary.checkpoint.c_str(), summary.checkpoint.c_str());
    }
    if (stopped) std::exit(130);
    throw std::runtime_error("training diverged: " + summary.message);
  }
  ModelProvenance provenance;
  provenance.method = "conditional";
  provenance.dataset = DatasetRecipe{
      dataset.at("samples").get<std::int64_t>(), dataset.at("validation").get<std::int64_t>(),
      dataset.at("test").get<std::int64_t>(), dataset.at("seed").get<std::uint64_t>()};
  provenance.recipe_json = nlohmann::json{{"train", nlohmann::json::parse(to_json(o))},
                                          {"conditional", nlohmann::json::parse(to_json(c))}}
                               .dump();
  provenance.summary_json = to_json(summary);
  const IkModel model(robot, prior, net, std::move(provenance));
  save_model(a.out, model);
  if (summary.termination == TrainTermination::kTimeBudget) {
    if (!a.quiet) {
      std::fprintf(stderr, "innik: time budget reached; continue with --resume %s\n",
                   o.checkpoint_path.c_str());
    }
  } else {
    std::remove(o.checkpoint_path.c_str());
  }
  if (a.json) {
    std::cout << nlohmann::json::parse(model.provenance().summary_json).dump(2) << "\n";
  } else if (!a.quiet) {
    std::fprintf(stderr, "%s\nwrote %s\n", summary.brief_report().c_str(), a.out.c_str());
  }
}

}  // namespace innik::cli
