// Helpers shared by the CLI's subcommands.
#pragma once

#include <atomic>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "innik/data/dataset.hpp"
#include "innik/model/model.hpp"
#include "innik/solve/solutions.hpp"

namespace CLI {
class App;
}

namespace innik::cli {

// Ends the command with `status` once its message is printed (an
// interrupted training: 130); main() returns it. Thrown, not exit(), so
// that destructors (reproduce --quick's temporary directory) run.
class ExitStatus : public std::exception {
 public:
  explicit ExitStatus(int status) : status_(status) {}
  int status() const { return status_; }
  const char* what() const noexcept override { return "exit"; }

 private:
  int status_;
};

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

// "a,b,..." -> vector; throws std::invalid_argument naming `option` unless
// it holds exactly `size` finite numbers within the float range.
Eigen::VectorXd parse_values(const std::string& text, int size, const std::string& option);
// parse_values for --pose.
Eigen::VectorXd parse_pose(const std::string& text, int size);

// The most solutions per pose compare and ablate score: their diversity and
// posterior-MMD metrics compare a pose's k solutions pairwise (k = 16000
// took 31 s for one pose); 1000 keeps a default run of 1000 poses within
// minutes.
constexpr int kMaxMetricSolutions = 1000;

// An option and the file it names.
using NamedPath = std::pair<std::string, std::string>;

// Throws std::invalid_argument naming `option` unless `path` can be written
// (innik::check_writable_file: a regular file or none, in a writable
// directory, its name and temporary name within NAME_MAX and PATH_MAX) and
// is none of the command's `inputs` nor of the files recorded by
// record_command_inputs (the same file by device and inode, so also through
// a symlink, a hard link or "./", or the same absolute path). The message
// names both options. Checked before any work, so that a typo costs neither
// a training run nor an input file.
void check_output_path(const std::string& option, const std::string& path,
                       const std::vector<NamedPath>& inputs = {});

// Records every file the parsed command line names to be read (--robot,
// --model, --resume, --data-cache of whichever subcommand runs), so that no
// command can write over one, even one whose own check forgot it. main()
// calls it once parsing is complete, before any command runs.
void record_command_inputs(const CLI::App& app);

// The dataset settings a model was trained with (its recipe's "dataset"),
// and the dataset they generate.
DatasetOptions dataset_options_of(const IkModel& model);
DataSplits dataset_of(const IkModel& model);

// Commands that work on the ex-post latents (plot latents, refit, ablate,
// eval --refit) refuse a conditional model: it has no ex-post network.
// Throws std::invalid_argument naming `option` and what the command needs.
void require_expost(const IkModel& model, const std::string& option, const std::string& needs);

// JSON helpers.
nlohmann::json to_json(const Eigen::VectorXd& v);

// Prints `j` (indented, one document) on stdout: the JSON of solve, data,
// eval and bench-ik. Throws std::runtime_error
// naming the first member that holds NaN or an infinity (which JSON would
// print as null, a silent wrong result) before anything is printed; text
// that is not UTF-8 is printed with U+FFFD in place of its bad bytes.
void print_result_json(const nlohmann::json& j);
void print_result_json(const nlohmann::ordered_json& j);

}  // namespace innik::cli
