// innik train's two halves: --method conditional (the conditional INN,
// docs/conditional.md) and the model file both write.
#pragma once

#include <memory>
#include <string>

#include "innik/train/train_model.hpp"
#include "train_command.hpp"

namespace innik::cli {

// Trains the conditional INN as m says (validated by run_train) and writes
// a.out.
void run_train_conditional(const TrainArgs& a, const std::shared_ptr<const Robot>& robot,
                           TrainModelOptions m);

// Saves the trained model to a.out, removes the checkpoint it supersedes
// (kept after a time budget) and prints the summary.
void write_trained_model(const TrainArgs& a, const TrainedModel& trained,
                         const std::string& checkpoint);

}  // namespace innik::cli
