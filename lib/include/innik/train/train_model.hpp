// Training a model from code: the whole pipeline `innik train` runs for one
// recipe (recipe.hpp): the dataset θ ~ prior (cached if asked), the network,
// training, the ex-post density fit, the provenance a model file records.
//
// The one file of train/ that builds an IkModel (model/): it assembles the
// stages, so it sits at their end. The library never prints: progress goes
// to a callback; the caller saves the model (save_model).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "innik/model/model.hpp"
#include "innik/train/recipe.hpp"
#include "innik/train/train.hpp"

namespace innik {

// What a run will train, known before any work (plan_training).
struct TrainPlan {
  int width = -1;                      // the network's width
  std::int64_t parameters = -1;        // trainable parameters
  std::int64_t training_samples = -1;  // rows of the training split
  int epochs = -1;                     // Adam's epochs plus NLopt's rounds
};

struct TrainModelOptions {
  // expost, expost-literal, bidirectional or conditional.
  std::string recipe = "expost";
  // The training loop: optimiser, epochs, batch, schedule, threads, budget,
  // checkpoint_path / resume_from, stop. Its method and loss weights are
  // the recipe's: start from recipe_train_options(recipe) and change what
  // you need. on_epoch is not used (train_model's progress is). A run
  // with a checkpoint_path leaves its checkpoint: remove it once the model
  // is saved (innik train does).
  TrainOptions train = recipe_train_options("expost");
  std::string prior;  // "", "uniform" or "gaussian" (prior_for)
  // The dataset: samples in all splits, validation and test min(10^4,
  // samples / 10) each; seed also seeds the weights, shuffling and mixtures.
  std::int64_t samples = std::int64_t{1} << 20;
  std::uint64_t seed = 0;
  std::string data_cache;  // a dataset cache file to reuse or write ("": none)
  // The network: ex-post width (0: expost_width of the robot; the
  // conditional network's is conditional_width), coupling blocks, units and
  // hidden layers per subnet, the log-scales' soft clamp.
  int width = 0, hidden = 512, blocks = 6, hidden_layers = 2;
  double clamp = 2.0;
  // Ex-post: the latent density (parse_density_spec's names; "": the
  // recipe's, recipe_default_density).
  std::string density;
  // Conditional: SoftFlow's s_max (0: off), training on poses resampled by
  // 1/density with its weight-ratio cap, new rows from the prior every
  // epoch (not with resample), the padding noise's std.
  double softflow = 0;
  bool resample = false, fresh_data = false;
  double resample_cap = 100, pad_std = 0.01;
  // Called once the data is ready, just before training starts.
  std::function<void(const TrainPlan&)> on_start;

  // False, with the reason naming the field in *why, when an option is not
  // usable for any robot (plan_training checks the rest).
  bool is_valid(std::string* why) const;
};

// Checks options against robot (is_valid, the prior, the width) and says
// what the run will train. Throws std::invalid_argument naming the field.
TrainPlan plan_training(const Robot& robot, const TrainModelOptions& options);

struct TrainedModel {
  // Null when the run stopped (kStopped, kForcedStop), diverged
  // (kNonFinite) or failed before any epoch; summary says which, and where
  // its checkpoint is.
  std::shared_ptr<const IkModel> model;
  TrainSummary summary;
  std::string density_notice;  // the density fit's message when it regularised
};

// Trains a model of robot as options say; progress is called after every
// epoch (return false to stop: termination kStopped). Writes only the data
// cache and the checkpoint options name. Throws std::invalid_argument
// naming the field (plan_training), FileError for unreadable files.
TrainedModel train_model(std::shared_ptr<const Robot> robot, const TrainModelOptions& options,
                         std::function<bool(const EpochReport&)> progress = {});

}  // namespace innik
