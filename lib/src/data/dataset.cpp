#include "innik/data/dataset.hpp"

#include <sys/stat.h>

#include "innik/core/parallel.hpp"
#include "innik/core/random_streams.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "core/json_text.hpp"
#include "core/safetensors.hpp"
#include "data/cache_checksum.hpp"
#include "innik/core/file_error.hpp"
#include "innik/core/input_file.hpp"

namespace innik {
namespace {

// Samples per random stream. Fixed forever: changing it changes every
// dataset a seed gives.
constexpr std::int64_t kChunk = 4096;
// The cache is a safetensors file (core/safetensors.hpp, the codec of the
// model files): six F64 tensors (the splits), the prior, and metadata with
// a checksum of the tensors (cache_checksum.hpp).
constexpr const char* kFormatName = "innik-dataset";
constexpr const char* kFormatVersion = "2";
const char* const kSplitNames[3] = {"train", "validation", "test"};

const std::string& metadata(const detail::TensorFile& file, const char* key,
                            const std::string& path) {
  const auto it = file.metadata.find(key);
  if (it == file.metadata.end()) {
    throw FileError(path, std::string("not an innik dataset cache (no metadata \"") + key + "\")");
  }
  return it->second;
}

Eigen::VectorXd read_vector(const detail::TensorFile& file, const std::string& name, int n,
                            const std::string& path) {
  // The limits may be infinite (no limit); mean and std are checked finite
  // by JointPrior.
  const std::vector<double> v = detail::read_f64_limits(file, name, {n}, path);
  return Eigen::Map<const Eigen::VectorXd>(v.data(), n);
}

RowMatrixXd read_matrix(const detail::TensorFile& file, const std::string& name, int cols,
                        const std::string& path) {
  const auto it = file.tensors.find(name);
  const std::int64_t rows = it == file.tensors.end() || it->second.shape.size() != 2
                                ? -1
                                : it->second.shape[0];
  const std::vector<double> v = detail::read_f64(file, name, {-1, cols}, path);
  // generate_dataset never writes an empty split.
  if (rows < 1) throw FileError(path, "bad cache: split " + name + " holds no samples");
  return Eigen::Map<const RowMatrixXd>(v.data(), rows, cols);
}

bool same_prior(const JointPrior& a, const JointPrior& b) {
  return a.kind() == b.kind() && a.dof() == b.dof() && a.mean() == b.mean() && a.std() == b.std() &&
         a.lower() == b.lower() && a.upper() == b.upper();
}

}  // namespace

namespace detail {

std::uint64_t dataset_cache_checksum(const TensorFile& file) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const auto& [name, tensor] : file.tensors) {
    for (const char c : tensor.bytes) {
      h ^= static_cast<unsigned char>(c);
      h *= 1099511628211ULL;
    }
  }
  return h;
}

}  // namespace detail

bool DatasetOptions::is_valid(std::string* why) const {
  std::ostringstream msg;
  if (samples < 3) {
    msg << "samples: need at least 3, got " << samples;
  } else if (samples > (std::int64_t{1} << 31)) {
    msg << "samples: at most 2^31, got " << samples;
  } else if (validation < 1 || test < 1) {
    msg << "validation/test: each needs at least 1 sample, got " << validation << " and " << test;
  } else if (validation + test >= samples) {
    msg << "samples: " << samples << " leaves no training data after " << validation
        << " validation and " << test << " test samples";
  } else if (threads < 0) {
    msg << "threads: must be >= 0 (0 = all cores), got " << threads;
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

DataSplits generate_dataset(const Robot& robot, const JointPrior& prior,
                            const DatasetOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  if (prior.dof() != robot.dof()) {
    throw std::invalid_argument("prior: has " + std::to_string(prior.dof()) +
                                " joints but the robot has " + std::to_string(robot.dof()));
  }
  const std::int64_t n = options.samples;
  const std::int64_t n_train = n - options.validation - options.test;
  const int dof = robot.dof(), m = robot.pose_dim();
  DataSplits out;
  // Sample i goes straight into its split: train, then validation, then test.
  Dataset* splits[3] = {&out.train, &out.validation, &out.test};
  const std::int64_t starts[4] = {0, n_train, n_train + options.validation, n};
  for (int s = 0; s < 3; ++s) {
    splits[s]->theta.resize(starts[s + 1] - starts[s], dof);
    splits[s]->pose.resize(starts[s + 1] - starts[s], m);
  }
  // Chunk c always draws from its own stream, whichever thread runs it.
  parallel_for(n, options.threads, kChunk, [&](int, std::int64_t begin, std::int64_t end) {
    Rng rng(stream_seed(options.seed, StreamDomain::kDatasetChunk,
                        static_cast<std::uint64_t>(begin / kChunk)));
    for (std::int64_t i = begin; i < end; ++i) {
      const int s = (i < starts[1]) ? 0 : (i < starts[2]) ? 1 : 2;
      const Eigen::Index row = i - starts[s];
      double* theta = splits[s]->theta.row(row).data();
      prior.sample(rng, theta);
      robot.evaluate(theta, splits[s]->pose.row(row).data(), nullptr);
    }
  });

  out.robot_id = robot.id();
  out.prior = prior;
  out.seed = options.seed;
  return out;
}

void save_dataset(const std::string& path, const DataSplits& data) {
  const std::int64_t dof = data.train.theta.cols(), m = data.train.pose.cols();
  detail::TensorFile file;
  const Dataset* splits[3] = {&data.train, &data.validation, &data.test};
  for (int s = 0; s < 3; ++s) {
    const std::string name = kSplitNames[s];
    file.tensors[name + ".theta"] = detail::make_tensor(splits[s]->theta.data(), {splits[s]->size(), dof});
    file.tensors[name + ".pose"] = detail::make_tensor(splits[s]->pose.data(), {splits[s]->size(), m});
  }
  file.tensors["prior.mean"] = detail::make_tensor(data.prior.mean().data(), {dof});
  file.tensors["prior.std"] = detail::make_tensor(data.prior.std().data(), {dof});
  file.tensors["prior.lower"] = detail::make_tensor(data.prior.lower().data(), {dof});
  file.tensors["prior.upper"] = detail::make_tensor(data.prior.upper().data(), {dof});
  file.metadata["format"] = kFormatName;
  file.metadata["format_version"] = kFormatVersion;
  file.metadata["robot"] = data.robot_id;
  file.metadata["seed"] = std::to_string(data.seed);
  // A uniform prior is not the Gaussian its four vectors would rebuild
  // (files without the key are Gaussian, as every file before it).
  if (data.prior.kind() == PriorKind::kUniform) file.metadata["prior_kind"] = "uniform";
  file.metadata["checksum"] = std::to_string(detail::dataset_cache_checksum(file));
  detail::save_safetensors(path, file);
}

namespace {
DataSplits decode_dataset_for(std::string_view bytes, const std::string& path, const Robot* known,
                              bool* other_robot);

std::string read_cache(const std::string& path) {
  return read_input_file(path, kMaxDatasetBytes, "a dataset cache");
}
}  // namespace

DataSplits load_dataset(const std::string& path) { return decode_dataset(read_cache(path), path); }

DataSplits load_dataset(const std::string& path, const Robot& robot) {
  return decode_dataset(read_cache(path), path, robot);
}

DataSplits decode_dataset(std::string_view bytes, const std::string& path) {
  return decode_dataset_for(bytes, path, nullptr, nullptr);
}

DataSplits decode_dataset(std::string_view bytes, const std::string& path, const Robot& robot) {
  return decode_dataset_for(bytes, path, &robot, nullptr);
}

namespace {

// decode_dataset with the shapes of `known` (its id must be the file's), or
// of the robot rebuilt from the file's id when known is null. A file of
// another robot throws, or, when other_robot is not null, sets it and
// returns nothing more than the file's metadata.
DataSplits decode_dataset_for(std::string_view bytes, const std::string& path, const Robot* known,
                              bool* other_robot) {
  const detail::TensorFile file = detail::decode_safetensors(bytes, path);
  if (metadata(file, "format", path) != kFormatName) {
    throw FileError(path, "not an innik dataset cache (format is not " + std::string(kFormatName) + ")");
  }
  const std::string& version = metadata(file, "format_version", path);
  if (version != kFormatVersion) {
    throw FileError(path, "dataset format version " + detail::quote(version) +
                              " is not supported (this build reads version " + kFormatVersion + ")");
  }
  if (metadata(file, "checksum", path) != std::to_string(detail::dataset_cache_checksum(file))) {
    throw FileError(path, "checksum mismatch: the file is corrupt");
  }
  DataSplits out;
  out.robot_id = metadata(file, "robot", path);
  const std::string& seed = metadata(file, "seed", path);
  if (seed.empty() || seed.size() > 20 || seed.find_first_not_of("0123456789") != std::string::npos ||
      (seed.size() == 20 && seed > "18446744073709551615")) {
    throw FileError(path, "bad metadata: seed " + detail::quote(seed) + " is not a 64-bit unsigned integer");
  }
  out.seed = std::stoull(seed);
  std::unique_ptr<Robot> rebuilt;
  if (known && out.robot_id != known->id()) {
    if (other_robot) {
      *other_robot = true;
      return out;
    }
    throw FileError(path, "made for robot " + detail::quote(out.robot_id) + ", not " +
                              detail::quote(known->id()));
  }
  if (!known) {
    try {
      rebuilt = robot_from_id(out.robot_id);
    } catch (const std::invalid_argument& e) {
      throw FileError(path, std::string("bad metadata: ") + e.what());
    }
  }
  const Robot* robot = known ? known : rebuilt.get();
  // Every shape must be the robot's, or rows would be read as another arm's.
  const int dof = robot->dof(), m = robot->pose_dim();
  const auto kind = file.metadata.find("prior_kind");
  const bool uniform = kind != file.metadata.end() && kind->second == "uniform";
  if (kind != file.metadata.end() && !uniform) {
    throw FileError(path,
                    "bad metadata: prior_kind " + detail::quote(kind->second) + " is not uniform");
  }
  try {
    const Eigen::VectorXd mean = read_vector(file, "prior.mean", dof, path),
                          std = read_vector(file, "prior.std", dof, path),
                          lower = read_vector(file, "prior.lower", dof, path),
                          upper = read_vector(file, "prior.upper", dof, path);
    out.prior = uniform ? JointPrior::uniform(lower, upper) : JointPrior(mean, std, lower, upper);
    if (uniform && (out.prior.mean() != mean || out.prior.std() != std)) {
      throw std::invalid_argument("the uniform prior's mean and std are not those of its limits");
    }
  } catch (const std::invalid_argument& e) {
    throw FileError(path, std::string("bad prior: ") + e.what());
  }
  Dataset* splits[3] = {&out.train, &out.validation, &out.test};
  for (int s = 0; s < 3; ++s) {
    const std::string name = kSplitNames[s];
    splits[s]->theta = read_matrix(file, name + ".theta", dof, path);
    splits[s]->pose = read_matrix(file, name + ".pose", m, path);
    if (splits[s]->theta.rows() != splits[s]->pose.rows()) {
      throw FileError(path, "bad cache: split " + name + " has " + std::to_string(splits[s]->theta.rows()) +
                                " joint rows but " + std::to_string(splits[s]->pose.rows()) + " pose rows");
    }
  }
  if (file.tensors.size() != 10) {
    throw FileError(path, "bad cache: " + std::to_string(file.tensors.size()) +
                              " tensors, expected the 6 splits and the 4 prior vectors");
  }
  return out;
}

}  // namespace

DataSplits load_or_generate_dataset(const std::string& path, const Robot& robot,
                                    const JointPrior& prior, const DatasetOptions& options) {
  if (!path.empty()) {
    try {
      // With the robot given, a URDF chain's cache is read too (its id
      // cannot rebuild the chain); another robot's cache is replaced.
      bool other_robot = false;
      DataSplits cached = decode_dataset_for(read_cache(path), path, &robot, &other_robot);
      if (!other_robot && cached.seed == options.seed && same_prior(cached.prior, prior) &&
          cached.train.size() == options.samples - options.validation - options.test &&
          cached.validation.size() == options.validation && cached.test.size() == options.test) {
        return cached;
      }
    } catch (const FileError& e) {
      // A missing cache is made below; a file that is not one (a model, a
      // typo naming other work) is never overwritten.
      struct stat st;
      if (::stat(path.c_str(), &st) == 0) {
        throw FileError(path, "exists but is not a usable dataset cache (" + e.problem() +
                                  "); not overwritten: remove it or choose another file");
      }
    }
  }
  DataSplits data = generate_dataset(robot, prior, options);
  if (!path.empty()) save_dataset(path, data);
  return data;
}

ColumnStats column_stats(const RowMatrixXd& m) {
  ColumnStats s;
  s.mean = m.colwise().mean();
  const Eigen::RowVectorXd mean_row = s.mean.transpose();
  s.std = ((m.rowwise() - mean_row).array().square().colwise().sum() /
           std::max<Eigen::Index>(1, m.rows() - 1))
              .sqrt()
              .transpose();
  s.min = m.colwise().minCoeff().transpose();
  s.max = m.colwise().maxCoeff().transpose();
  return s;
}

}  // namespace innik
