#include "innik/train/train_model.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "innik/data/feature_dataset.hpp"
#include "innik/nn/conditional_inn.hpp"
#include "innik/robot/feature_view.hpp"
#include "innik/robot/prior.hpp"
#include "innik/train/conditional_train.hpp"
#include "innik/train/density_spec.hpp"

namespace innik {
namespace {

bool known_recipe(const std::string& r) {
  return r == "expost" || r == "expost-literal" || r == "bidirectional" || r == "conditional";
}

DatasetOptions dataset_options(const TrainModelOptions& o) {
  DatasetOptions d;
  d.samples = o.samples;
  d.seed = o.seed;
  d.validation = std::min<std::int64_t>(10000, o.samples / 10);
  d.test = std::min<std::int64_t>(10000, o.samples / 10);
  return d;
}

ExPostDensitySpec density_spec(const TrainModelOptions& o) {
  return density_spec_for_fit(o.density.empty() ? recipe_default_density(o.recipe) : o.density,
                              o.seed);
}

InnConfig expost_config(const Robot& robot, const TrainModelOptions& o) {
  InnConfig c;
  // The ex-post INN maps θ (padded) to [pose features, z]: a full 6-D pose
  // of a 7-joint arm needs a wider network than the arm
  // (robot/feature_view.hpp).
  c.dim = o.width > 0 ? o.width : expost_width(robot);
  c.blocks = o.blocks;
  c.hidden = o.hidden;
  c.hidden_layers = o.hidden_layers;
  c.clamp = o.clamp;
  c.seed = o.seed;
  return c;
}

ConditionalInnConfig conditional_config(const Robot& robot, const TrainModelOptions& o) {
  ConditionalInnConfig c;
  c.dof = robot.dof();
  c.dim = conditional_width(c.dof);
  c.softflow = o.softflow > 0;
  c.cond_dim = robot.pose_feature_dim() + (c.softflow ? 1 : 0);
  c.blocks = o.blocks;
  c.hidden = o.hidden;
  c.hidden_layers = o.hidden_layers;
  c.clamp = o.clamp;
  c.pad_std = o.pad_std;
  c.seed = o.seed;
  return c;
}

ConditionalTrainOptions conditional_options(const TrainModelOptions& o) {
  ConditionalTrainOptions c;
  c.softflow_max = o.softflow;
  c.resample = o.resample;
  c.fresh_data = o.fresh_data;
  c.resample_options.cap = o.resample_cap;
  c.resample_options.seed = o.seed;
  return c;
}

// A run that stopped, diverged or failed before any epoch has no weights to
// keep (NLopt's failure after some rounds leaves the best point found).
bool has_weights(const TrainSummary& s) {
  return s.termination != TrainTermination::kStopped &&
         s.termination != TrainTermination::kForcedStop &&
         s.termination != TrainTermination::kNonFinite &&
         !(s.termination == TrainTermination::kFailure && s.history.empty());
}

ModelProvenance provenance_of(const TrainModelOptions& o, const TrainSummary& summary,
                              const nlohmann::json& recipe) {
  const DatasetOptions d = dataset_options(o);
  ModelProvenance p;
  p.method = o.recipe;
  p.dataset = DatasetRecipe{d.samples, d.validation, d.test, d.seed};
  p.recipe_json = recipe.dump();
  p.summary_json = to_json(summary);
  return p;
}

TrainedModel train_expost(std::shared_ptr<const Robot> robot, const JointPrior& prior,
                          const TrainModelOptions& options, const TrainPlan& plan,
                          const DataSplits& data, TrainOptions o) {
  const ExPostDensitySpec spec = density_spec(options);
  Inn<float> inn(expost_config(*robot, options));
  // The network trains on the robot as it sees it: θ padded, the pose as
  // its features; where neither changes anything, on the robot itself.
  const bool padded = plan.width != robot->dof() || robot->pose_feature_dim() != robot->pose_dim();
  const PaddedFeatureView view(robot, plan.width);
  const Robot& seen = padded ? static_cast<const Robot&>(view) : *robot;
  const DataSplits seen_data = padded ? feature_splits(view, data) : DataSplits{};
  const DataSplits& train_data = padded ? seen_data : data;
  if (options.on_start) options.on_start(plan);
  TrainedModel result;
  result.summary = train(inn, seen, train_data, o);
  if (!has_weights(result.summary)) return result;

  // Step 2 (paper Sec. 3): fit the density to z = g_z(θ) over the training set.
  ExPostFitReport fit;
  std::shared_ptr<const LatentDensity> density =
      fit_expost_density(spec, inn, train_data.train, &fit);
  if (fit.regularized) result.density_notice = fit.message;
  const nlohmann::json recipe = {
      {"train", nlohmann::json::parse(to_json(o))},
      {"density", density_spec_name(spec)},
      {"density_fit", nlohmann::json::parse(density_fit_to_json(spec, fit))},
  };
  result.model = std::make_shared<const IkModel>(robot, prior, inn, std::move(density),
                                                 provenance_of(options, result.summary, recipe));
  return result;
}

TrainedModel train_conditional_model(std::shared_ptr<const Robot> robot, const JointPrior& prior,
                                     const TrainModelOptions& options, const TrainPlan& plan,
                                     const DataSplits& data, const TrainOptions& o) {
  const ConditionalTrainOptions c = conditional_options(options);
  auto net = std::make_shared<ConditionalInn<float>>(conditional_config(*robot, options));
  fit_condition_normalization(*net, *robot, data.train);
  if (options.on_start) options.on_start(plan);
  TrainedModel result;
  result.summary = train_conditional(*net, *robot, data, o, c);
  if (!has_weights(result.summary)) return result;
  const nlohmann::json recipe = {{"train", nlohmann::json::parse(to_json(o))},
                                 {"conditional", nlohmann::json::parse(to_json(c))}};
  result.model = std::make_shared<const IkModel>(robot, prior, net,
                                                 provenance_of(options, result.summary, recipe));
  return result;
}

}  // namespace

bool TrainModelOptions::is_valid(std::string* why) const {
  std::ostringstream msg;
  const bool conditional = recipe == "conditional";
  const TrainMethod method =
      recipe == "bidirectional" ? TrainMethod::kBidirectional : TrainMethod::kExPost;
  std::string w;
  if (!known_recipe(recipe)) {
    msg << "recipe: unknown '" << recipe
        << "' (expected expost, expost-literal, bidirectional or conditional)";
  } else if (samples < 1000) {
    msg << "samples: must be >= 1000, got " << samples;
  } else if (!train.is_valid(&w)) {
    msg << w;
  } else if (train.method != method) {
    msg << "train.method: must be " << train_method_name(method) << " for recipe " << recipe
        << " (start from recipe_train_options)";
  } else if (conditional && train.optimizer != TrainOptimizer::kAdam) {
    msg << "optimizer: the conditional INN trains with adam only";
  } else if (conditional && fresh_data && resample) {
    msg << "fresh_data: cannot be combined with resample (fresh rows come from the prior)";
  } else if (!(softflow >= 0) || !std::isfinite(softflow)) {
    msg << "softflow: must be finite and >= 0, got " << softflow;
  } else if (std::string r; conditional && !conditional_options(*this).is_valid(&r)) {
    msg << "resample_cap: " << r;
  } else {
    try {
      density_spec(*this);  // parses the name
      return true;
    } catch (const std::invalid_argument& e) {
      msg << e.what();
    }
  }
  if (why) *why = msg.str();
  return false;
}

TrainPlan plan_training(const Robot& robot, const TrainModelOptions& o) {
  prior_for(o.prior, robot);  // refuses an unknown prior or one the robot cannot have
  std::string why;
  if (!o.is_valid(&why)) throw std::invalid_argument(why);
  const DatasetOptions d = dataset_options(o);
  TrainPlan plan;
  plan.training_samples = d.samples - d.validation - d.test;
  const TrainOptions& t = o.train;
  plan.epochs = (t.optimizer == TrainOptimizer::kNlopt ? 0 : t.epochs) +
                (t.optimizer == TrainOptimizer::kAdam ? 0 : t.nlopt_rounds);
  if (o.recipe == "conditional") {
    const ConditionalInnConfig config = conditional_config(robot, o);
    if (!config.is_valid(&why)) throw std::invalid_argument(why);
    plan.width = config.dim;
    plan.parameters = ConditionalInn<float>(config).num_params();
    return plan;
  }
  const InnConfig config = expost_config(robot, o);
  if (!config.is_valid(&why)) throw std::invalid_argument(why);
  if (!expost_width_fits(robot, config.dim)) {
    throw std::invalid_argument("width: " + std::to_string(config.dim) + " for " + robot.id() +
                                " (" + std::to_string(robot.dof()) + " joints, " +
                                std::to_string(robot.pose_feature_dim()) +
                                " pose features) leaves no latent dimension; at least " +
                                std::to_string(expost_width(robot)) + " fits");
  }
  plan.width = config.dim;
  plan.parameters = Inn<float>(config).num_params();
  return plan;
}

TrainedModel train_model(std::shared_ptr<const Robot> robot, const TrainModelOptions& options,
                         std::function<bool(const EpochReport&)> progress) {
  if (!robot) throw std::invalid_argument("robot: is null");
  const TrainPlan plan = plan_training(*robot, options);
  const JointPrior prior = prior_for(options.prior, *robot);
  const DataSplits data =
      load_or_generate_dataset(options.data_cache, *robot, prior, dataset_options(options));
  TrainOptions o = options.train;
  o.on_epoch = std::move(progress);
  if (options.recipe == "conditional") {
    return train_conditional_model(robot, prior, options, plan, data, o);
  }
  return train_expost(robot, prior, options, plan, data, std::move(o));
}

}  // namespace innik
