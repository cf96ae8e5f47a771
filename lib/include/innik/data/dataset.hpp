// Training data: joint vectors drawn from the prior and their poses.
//
// Generation is deterministic from a seed whatever the thread count: the
// samples are cut into fixed chunks, and chunk c draws from its own stream
// stream (seed, kDatasetChunk, c) of core/random_streams.hpp.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "innik/robot/kinematics.hpp"
#include "innik/robot/prior.hpp"

namespace innik {

// N samples: theta is N×dof (rad), pose N×pose_dim; row i of pose is
// forward(row i of theta).
struct Dataset {
  RowMatrixXd theta;
  RowMatrixXd pose;
  Eigen::Index size() const { return theta.rows(); }
};

struct DatasetOptions {
  // The paper's sizes: 2^20 samples, 10^4 for validation and 10^4 for test
  // set aside, the rest for training.
  std::int64_t samples = std::int64_t{1} << 20;
  std::int64_t validation = 10000;
  std::int64_t test = 10000;
  std::uint64_t seed = 0;
  // Threads for generation; 0 means all cores. Results do not depend on it.
  int threads = 0;

  // False, with the reason in *why, when the sizes are not usable.
  bool is_valid(std::string* why) const;
};

// The three splits, with what produced them (recorded in cache files and
// models so that mismatches are caught).
struct DataSplits {
  Dataset train, validation, test;
  std::string robot_id;
  JointPrior prior = JointPrior::paper(2);
  std::uint64_t seed = 0;
};

// Draws options.samples joint vectors from the prior and computes their
// poses; the first train rows form the training split, then validation, then
// test. Throws std::invalid_argument when the options are invalid or the
// prior's dof differs from the robot's.
DataSplits generate_dataset(const Robot& robot, const JointPrior& prior,
                            const DatasetOptions& options);

// The binary cache: a header (magic, format version, robot id, prior, seed,
// split sizes), the data as little-endian doubles, and a checksum. Written
// atomically.
void save_dataset(const std::string& path, const DataSplits& data);
// Validates everything (magic, version, sizes against the file size, robot
// id, finite values, checksum) and throws FileError naming the file and the
// problem.
DataSplits load_dataset(const std::string& path);
// The same from bytes in memory (fuzzing, tests); path_for_errors names the
// source in messages.
DataSplits decode_dataset(std::string_view bytes, const std::string& path_for_errors);
// The same for a cache of `robot`, whose id need not rebuild it (a URDF
// chain's "urdf[...]" holds the file's hash, not its content): the shapes
// are robot's, and a file made for another robot id throws FileError
// naming both ids.
DataSplits load_dataset(const std::string& path, const Robot& robot);
DataSplits decode_dataset(std::string_view bytes, const std::string& path_for_errors,
                          const Robot& robot);

// Loads `path` when it holds exactly the dataset that these arguments would
// generate, otherwise generates it and (when path is not empty) writes it.
// A cache made with other settings is replaced; a file that exists but does
// not load as a cache (a model, a truncated file) throws FileError and is
// left as it is.
DataSplits load_or_generate_dataset(const std::string& path, const Robot& robot,
                                    const JointPrior& prior, const DatasetOptions& options);

// Per-column statistics of a matrix: for printing dataset summaries.
struct ColumnStats {
  Eigen::VectorXd mean, std, min, max;
};
ColumnStats column_stats(const RowMatrixXd& m);

}  // namespace innik
