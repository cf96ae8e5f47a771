// Training checkpoints: the parameters, every optimiser's state and the
// run's position, in a safetensors file, so an interrupted run resumes to
// the same result.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "innik/train/train.hpp"

namespace innik::detail {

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
std::string run_context(const Inn<float>& inn, const Robot& robot, const DataSplits& data);

// The phases' optimiser names and epochs, as JSON text.
std::string phase_names(const std::vector<OptimizerPhase>& phases);

void write_checkpoint(const std::string& path, const Inn<float>& inn,
                      const std::vector<OptimizerPhase>& phases, const Progress& p,
                      const TrainOptions& options, const std::string& context);

// Reads a checkpoint into inn, the phases' optimisers and p, after parsing
// and checking all of it, so that a bad file leaves them as they were. The
// run's identity (options, context, phases) comes back in saved_options for
// the caller to check; a checkpoint of other phases loads no optimiser state.
void read_checkpoint(const std::string& path, Inn<float>& inn,
                     const std::vector<OptimizerPhase>& phases, Progress& p,
                     nlohmann::json& saved_options);

}  // namespace innik::detail
