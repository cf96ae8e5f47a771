// innik train --method conditional: the conditional INN (docs/conditional.md).
#pragma once

#include <memory>
#include <nlohmann/json.hpp>

#include "innik/data/dataset.hpp"
#include "innik/train/train.hpp"
#include "train_command.hpp"

namespace innik::cli {

// Trains on data with the options run_train built (o: Adam's settings,
// budget, checkpoints) and writes a.out. dataset: the dataset settings for
// the model's recipe.
void run_train_conditional(const TrainArgs& a, std::shared_ptr<const Robot> robot,
                           const JointPrior& prior, TrainOptions o, const DataSplits& data,
                           const nlohmann::json& dataset);

}  // namespace innik::cli
