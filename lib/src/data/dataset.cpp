#include "innik/data/dataset.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "core/atomic_file.hpp"
#include "innik/core/file_error.hpp"

namespace innik {
namespace {

// Samples per random stream. Fixed forever: changing it changes every
// dataset a seed gives.
constexpr std::int64_t kChunk = 4096;
constexpr char kMagic[8] = {'I', 'N', 'N', 'I', 'K', 'D', 'A', 'T'};
constexpr std::uint32_t kFormatVersion = 1;

int resolve_threads(int threads) {
  if (threads > 0) return threads;
  return std::max(1u, std::thread::hardware_concurrency());
}

std::uint64_t fnv1a(const char* data, std::size_t n) {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 1099511628211ULL;
  }
  return h;
}

// Little-endian writer and bounds-checked reader over a byte string.
class Writer {
 public:
  template <typename T>
  void put(const T& v) {
    out_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void put_bytes(const void* p, std::size_t n) { out_.append(static_cast<const char*>(p), n); }
  std::string& str() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(std::string_view bytes, const std::string& path) : bytes_(bytes), path_(path) {}
  template <typename T>
  T get(const char* what) {
    T v;
    get_bytes(&v, sizeof(T), what);
    return v;
  }
  void get_bytes(void* p, std::size_t n, const char* what) {
    if (n > bytes_.size() - pos_) {
      throw FileError(path_, std::string("truncated: file ends inside the ") + what + " (" +
                                 std::to_string(bytes_.size()) + " bytes)");
    }
    if (n == 0) return;  // p may be an empty matrix's null data()
    std::memcpy(p, bytes_.data() + pos_, n);
    pos_ += n;
  }
  std::size_t remaining() const { return bytes_.size() - pos_; }
  std::size_t pos() const { return pos_; }

 private:
  std::string_view bytes_;
  const std::string& path_;
  std::size_t pos_ = 0;
};

void put_vector(Writer& w, const Eigen::VectorXd& v) {
  w.put_bytes(v.data(), sizeof(double) * v.size());
}

Eigen::VectorXd get_vector(Reader& r, int n, const char* what) {
  Eigen::VectorXd v(n);
  r.get_bytes(v.data(), sizeof(double) * n, what);
  return v;
}

bool same_prior(const JointPrior& a, const JointPrior& b) {
  return a.dof() == b.dof() && a.mean() == b.mean() && a.std() == b.std() &&
         a.lower() == b.lower() && a.upper() == b.upper();
}

}  // namespace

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
  const std::int64_t chunks = (n + kChunk - 1) / kChunk;
  const int threads =
      static_cast<int>(std::min<std::int64_t>(resolve_threads(options.threads), chunks));
  auto work = [&](int t) {
    for (std::int64_t c = t; c < chunks; c += threads) {
      Rng rng(derive_seed(options.seed, static_cast<std::uint64_t>(c)));
      const std::int64_t end = std::min(n, (c + 1) * kChunk);
      for (std::int64_t i = c * kChunk; i < end; ++i) {
        const int s = (i < starts[1]) ? 0 : (i < starts[2]) ? 1 : 2;
        const Eigen::Index row = i - starts[s];
        double* theta = splits[s]->theta.row(row).data();
        prior.sample(rng, theta);
        robot.evaluate(theta, splits[s]->pose.row(row).data(), nullptr);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (auto& th : pool) th.join();

  out.robot_id = robot.id();
  out.prior = prior;
  out.seed = options.seed;
  return out;
}

void save_dataset(const std::string& path, const DataSplits& data) {
  const int dof = static_cast<int>(data.train.theta.cols());
  const int m = static_cast<int>(data.train.pose.cols());
  Writer w;
  w.put_bytes(kMagic, sizeof(kMagic));
  w.put(kFormatVersion);
  w.put(static_cast<std::uint32_t>(dof));
  w.put(static_cast<std::uint32_t>(m));
  w.put(static_cast<std::uint32_t>(data.robot_id.size()));
  w.put_bytes(data.robot_id.data(), data.robot_id.size());
  w.put(data.seed);
  put_vector(w, data.prior.mean());
  put_vector(w, data.prior.std());
  put_vector(w, data.prior.lower());
  put_vector(w, data.prior.upper());
  for (const Dataset* d : {&data.train, &data.validation, &data.test}) {
    w.put(static_cast<std::uint64_t>(d->size()));
  }
  for (const Dataset* d : {&data.train, &data.validation, &data.test}) {
    w.put_bytes(d->theta.data(), sizeof(double) * d->theta.size());
    w.put_bytes(d->pose.data(), sizeof(double) * d->pose.size());
  }
  const std::uint64_t sum = fnv1a(w.str().data(), w.str().size());
  w.put(sum);
  detail::write_file_atomically(path, w.str());
}

DataSplits load_dataset(const std::string& path) {
  return decode_dataset(detail::read_whole_file(path), path);
}

DataSplits decode_dataset(std::string_view bytes, const std::string& path) {
  Reader r(bytes, path);
  char magic[8];
  r.get_bytes(magic, sizeof(magic), "magic number");
  if (std::memcmp(magic, kMagic, sizeof(magic)) != 0) {
    throw FileError(path, "not an innik dataset cache (bad magic number)");
  }
  const auto version = r.get<std::uint32_t>("format version");
  if (version != kFormatVersion) {
    throw FileError(path, "dataset format version " + std::to_string(version) +
                              " is not supported (this build reads version " +
                              std::to_string(kFormatVersion) + ")");
  }
  const auto dof = r.get<std::uint32_t>("header");
  const auto m = r.get<std::uint32_t>("header");
  const auto id_len = r.get<std::uint32_t>("header");
  if (dof < 1 || dof > 1024 || m < 1 || m > 64 || id_len > 4096) {
    throw FileError(path, "implausible header (dof " + std::to_string(dof) + ", pose size " +
                              std::to_string(m) + ", robot id length " + std::to_string(id_len) +
                              ")");
  }
  // The checksum covers everything before it; check it before trusting sizes.
  if (bytes.size() < sizeof(std::uint64_t)) throw FileError(path, "truncated");
  std::uint64_t stored;
  std::memcpy(&stored, bytes.data() + bytes.size() - sizeof(stored), sizeof(stored));
  std::string robot_id(id_len, '\0');
  r.get_bytes(robot_id.data(), id_len, "robot id");
  DataSplits out;
  out.robot_id = robot_id;
  out.seed = r.get<std::uint64_t>("header");
  Eigen::VectorXd mean = get_vector(r, dof, "prior");
  Eigen::VectorXd std = get_vector(r, dof, "prior");
  Eigen::VectorXd lower = get_vector(r, dof, "prior");
  Eigen::VectorXd upper = get_vector(r, dof, "prior");
  std::uint64_t sizes[3];
  for (auto& s : sizes) s = r.get<std::uint64_t>("split sizes");
  // Every length is checked against what the file holds before allocating.
  const std::uint64_t row_bytes = sizeof(double) * (dof + m);
  const std::uint64_t payload = r.remaining();
  std::uint64_t rows = 0;
  for (auto s : sizes) {
    // generate_dataset never writes an empty split.
    if (s == 0) throw FileError(path, "bad header: a split holds no samples");
    if (s > payload / row_bytes) throw FileError(path, "split sizes exceed the file's size");
    rows += s;
  }
  if (rows * row_bytes + sizeof(std::uint64_t) != payload) {
    throw FileError(path, "size mismatch: header promises " + std::to_string(rows) +
                              " samples, file holds " + std::to_string(payload) +
                              " bytes of data (truncated or padded)");
  }
  if (fnv1a(bytes.data(), bytes.size() - sizeof(stored)) != stored) {
    throw FileError(path, "checksum mismatch: the file is corrupt");
  }
  std::unique_ptr<Robot> robot;
  try {
    out.prior = JointPrior(mean, std, lower, upper);
    robot = robot_from_id(robot_id);
  } catch (const std::invalid_argument& e) {
    throw FileError(path, std::string("bad header: ") + e.what());
  }
  // The sizes must be those of the robot the cache names, or its rows would
  // be read as another arm's.
  if (static_cast<std::uint32_t>(robot->dof()) != dof ||
      static_cast<std::uint32_t>(robot->pose_dim()) != m) {
    throw FileError(path, "bad header: robot " + robot_id + " has dof " +
                              std::to_string(robot->dof()) + " and pose size " +
                              std::to_string(robot->pose_dim()) + ", the header says " +
                              std::to_string(dof) + " and " + std::to_string(m));
  }
  Dataset* splits[3] = {&out.train, &out.validation, &out.test};
  for (int s = 0; s < 3; ++s) {
    splits[s]->theta.resize(static_cast<Eigen::Index>(sizes[s]), dof);
    splits[s]->pose.resize(static_cast<Eigen::Index>(sizes[s]), m);
    r.get_bytes(splits[s]->theta.data(), sizeof(double) * splits[s]->theta.size(), "data");
    r.get_bytes(splits[s]->pose.data(), sizeof(double) * splits[s]->pose.size(), "data");
    if (!splits[s]->theta.allFinite() || !splits[s]->pose.allFinite()) {
      throw FileError(path, "data holds non-finite values");
    }
  }
  return out;
}

DataSplits load_or_generate_dataset(const std::string& path, const Robot& robot,
                                    const JointPrior& prior, const DatasetOptions& options) {
  if (!path.empty()) {
    try {
      DataSplits cached = load_dataset(path);
      if (cached.robot_id == robot.id() && cached.seed == options.seed &&
          same_prior(cached.prior, prior) &&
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
