// Helpers shared by the CLI's subcommands.
#pragma once

#include <atomic>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "innik/data/dataset.hpp"
#include "innik/model/model.hpp"
#include "innik/solve/solutions.hpp"

namespace innik::cli {

// Set by SIGINT/SIGTERM once install_interrupt_handlers() ran; a second
// signal ends the process at once.
std::atomic<bool>& interrupted();
void install_interrupt_handlers();
// Back to the default (Ctrl-C ends the process), once nothing checkpoints.
void restore_interrupt_handlers();

// solver.solve(pose_i, k) for every row of poses, one at a time on this
// thread (so per-pose times are those of a single solve); throws
// std::runtime_error("interrupted") once Ctrl-C was pressed.
template <typename Solver>
std::vector<Solutions> solve_each(const Solver& solver, const RowMatrixXd& poses, int k) {
  std::vector<Solutions> out;
  out.reserve(static_cast<std::size_t>(poses.rows()));
  for (Eigen::Index i = 0; i < poses.rows(); ++i) {
    if (interrupted()) throw std::runtime_error("interrupted");
    out.push_back(solver.solve(poses.row(i).transpose(), k));
  }
  return out;
}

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
