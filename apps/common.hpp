// Helpers shared by the CLI's subcommands.
#pragma once

#include <atomic>
#include <nlohmann/json.hpp>
#include <string>

#include "innik/dataset.hpp"
#include "innik/model.hpp"

namespace innik::cli {

// Set by SIGINT/SIGTERM once install_interrupt_handlers() ran; a second
// signal ends the process at once.
std::atomic<bool>& interrupted();
void install_interrupt_handlers();
// Back to the default (Ctrl-C ends the process), once nothing checkpoints.
void restore_interrupt_handlers();

// "x,y" -> vector; throws std::invalid_argument naming --pose unless it
// holds exactly `size` finite numbers.
Eigen::VectorXd parse_pose(const std::string& text, int size);

// Throws std::invalid_argument naming `option` unless `path` can be written:
// not a directory, in a directory that exists. Checked before long work so
// that a typo does not cost a whole training run.
void check_output_path(const std::string& option, const std::string& path);

// The dataset settings a model was trained with (its recipe's "dataset"),
// and the dataset they generate.
DatasetOptions dataset_options_of(const IkModel& model);
DataSplits dataset_of(const IkModel& model);

// JSON helpers.
nlohmann::json to_json(const Eigen::VectorXd& v);

}  // namespace innik::cli
