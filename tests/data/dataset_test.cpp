#include "innik/data/dataset.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/safetensors.hpp"

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "innik/core/file_error.hpp"
#include "innik/robot/urdf.hpp"

namespace innik {
namespace {

using ::testing::HasSubstr;

DatasetOptions small(std::uint64_t seed, int threads = 1) {
  DatasetOptions o;
  o.samples = 20000;
  o.validation = 1000;
  o.test = 500;
  o.seed = seed;
  o.threads = threads;
  return o;
}

std::string bytes_of(const RowMatrixXd& m) {
  return std::string(reinterpret_cast<const char*>(m.data()), sizeof(double) * m.size());
}

TEST(Dataset, SameSeedIdenticalBytesWhateverTheThreads) {
  const PlanarChain arm = paper_arm(5);
  const JointPrior prior = JointPrior::paper(5);
  const DataSplits a = generate_dataset(arm, prior, small(42, 1));
  const DataSplits b = generate_dataset(arm, prior, small(42, 2));
  const DataSplits c = generate_dataset(arm, prior, small(42, 7));
  for (const DataSplits* other : {&b, &c}) {
    EXPECT_EQ(bytes_of(a.train.theta), bytes_of(other->train.theta));
    EXPECT_EQ(bytes_of(a.train.pose), bytes_of(other->train.pose));
    EXPECT_EQ(bytes_of(a.validation.theta), bytes_of(other->validation.theta));
    EXPECT_EQ(bytes_of(a.test.pose), bytes_of(other->test.pose));
  }
}

TEST(Dataset, DifferentSeedsDiffer) {
  const PlanarChain arm = paper_arm(4);
  const JointPrior prior = JointPrior::paper(4);
  const DataSplits a = generate_dataset(arm, prior, small(1));
  const DataSplits b = generate_dataset(arm, prior, small(2));
  EXPECT_NE(bytes_of(a.train.theta), bytes_of(b.train.theta));
  // Not just a shift: no row of the first chunk repeats.
  EXPECT_NE(a.train.theta.row(0), b.train.theta.row(0));
}

TEST(Dataset, PaperSplitSizes) {
  const DatasetOptions defaults;
  EXPECT_EQ(defaults.samples, 1 << 20);
  EXPECT_EQ(defaults.validation, 10000);
  EXPECT_EQ(defaults.test, 10000);
  const PlanarChain arm = paper_arm(6);
  const DataSplits d = generate_dataset(arm, JointPrior::paper(6), defaults);
  EXPECT_EQ(d.train.size(), (1 << 20) - 20000);
  EXPECT_EQ(d.validation.size(), 10000);
  EXPECT_EQ(d.test.size(), 10000);
  EXPECT_EQ(d.train.theta.cols(), 6);
  EXPECT_EQ(d.train.pose.cols(), 2);
  // Poses are the forward kinematics of their joints.
  for (Eigen::Index i : {Eigen::Index{0}, Eigen::Index{12345}, d.train.size() - 1}) {
    const Eigen::VectorXd p = arm.forward(d.train.theta.row(i).transpose());
    EXPECT_EQ(d.train.pose(i, 0), p[0]);
    EXPECT_EQ(d.train.pose(i, 1), p[1]);
  }
  // Joint statistics within 5 standard errors of the prior N(0, 0.5²).
  const ColumnStats s = column_stats(d.train.theta);
  const double n = static_cast<double>(d.train.size());
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(s.mean[j], 0.0, 5 * 0.5 / std::sqrt(n));
    EXPECT_NEAR(s.std[j], 0.5, 5 * 0.5 / std::sqrt(2 * n));
  }
}

TEST(Dataset, TruncatedPriorRespected) {
  const PlanarChain arm = paper_arm(4);
  const JointPrior prior(Eigen::VectorXd::Zero(4), Eigen::VectorXd::Constant(4, 0.5),
                         Eigen::VectorXd::Constant(4, -0.2), Eigen::VectorXd::Constant(4, 0.4));
  const DataSplits d = generate_dataset(arm, prior, small(3, 2));
  for (const Dataset* s : {&d.train, &d.validation, &d.test}) {
    EXPECT_GE(s->theta.minCoeff(), -0.2);
    EXPECT_LE(s->theta.maxCoeff(), 0.4);
  }
}

TEST(Dataset, RejectsBadOptions) {
  const PlanarChain arm = paper_arm(4);
  DatasetOptions o = small(0);
  o.validation = 0;
  EXPECT_THROW(generate_dataset(arm, JointPrior::paper(4), o), std::invalid_argument);
  o = small(0);
  o.samples = 1500;  // 1000 + 500 leaves nothing to train on
  try {
    generate_dataset(arm, JointPrior::paper(4), o);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("samples"));
  }
  try {
    generate_dataset(arm, JointPrior::paper(5), small(0));
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("prior"));
  }
}

class DatasetFile : public ::testing::Test {
 protected:
  // One file per test: ctest runs tests of this fixture in parallel.
  std::string path_ = ::testing::TempDir() + "innik_dataset_" +
                      ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".bin";
  void TearDown() override { std::remove(path_.c_str()); }
  void write_raw(const std::string& bytes) { std::ofstream(path_, std::ios::binary) << bytes; }
  std::string read_raw() {
    std::ifstream in(path_, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  void expect_refused(const std::string& problem) {
    try {
      load_dataset(path_);
      ADD_FAILURE() << "accepted a bad file; expected: " << problem;
    } catch (const FileError& e) {
      EXPECT_THAT(e.what(), HasSubstr(path_));
      EXPECT_THAT(e.what(), HasSubstr(problem));
    }
  }
};

TEST_F(DatasetFile, RoundTrip) {
  const PlanarChain arm = paper_arm(4);
  const JointPrior prior(Eigen::VectorXd::Zero(4), Eigen::VectorXd::Constant(4, 0.5),
                         Eigen::VectorXd::Constant(4, -1.0), Eigen::VectorXd::Constant(4, 1.0));
  const DataSplits d = generate_dataset(arm, prior, small(8));
  save_dataset(path_, d);
  const DataSplits e = load_dataset(path_);
  EXPECT_EQ(e.robot_id, arm.id());
  EXPECT_EQ(e.seed, 8u);
  EXPECT_EQ(e.prior.lower(), prior.lower());
  EXPECT_EQ(bytes_of(e.train.theta), bytes_of(d.train.theta));
  EXPECT_EQ(bytes_of(e.validation.pose), bytes_of(d.validation.pose));
  EXPECT_EQ(bytes_of(e.test.theta), bytes_of(d.test.theta));
}

TEST_F(DatasetFile, TruncatedFilesRefused) {
  const PlanarChain arm = paper_arm(4);
  DatasetOptions o = small(1);
  o.samples = 40;
  o.validation = 5;
  o.test = 5;
  save_dataset(path_, generate_dataset(arm, JointPrior::paper(4), o));
  const std::string good = read_raw();
  for (std::size_t len = 0; len < good.size(); ++len) {
    write_raw(good.substr(0, len));
    EXPECT_THROW(load_dataset(path_), FileError) << "length " << len;
  }
  write_raw(good.substr(0, good.size() - 100));
  expect_refused("beyond the data buffer");
}

TEST_F(DatasetFile, ForeignAndCorruptFilesRefused) {
  write_raw("");
  expect_refused("too short");
  write_raw("PK\x03\x04 this is a zip file, not a dataset");
  expect_refused("header");
  // A model file (or any other safetensors file) is not a cache.
  detail::TensorFile other;
  other.metadata["format"] = "innik-model";
  detail::save_safetensors(path_, other);
  expect_refused("not an innik dataset cache");
  const PlanarChain arm = paper_arm(4);
  DatasetOptions o = small(1);
  o.samples = 40;
  o.validation = 5;
  o.test = 5;
  save_dataset(path_, generate_dataset(arm, JointPrior::paper(4), o));
  std::string bytes = read_raw();
  bytes[bytes.size() / 2] ^= 0x10;
  write_raw(bytes);
  expect_refused("checksum");
  bytes[bytes.size() / 2] ^= 0x10;  // repaired
  write_raw(bytes);
  detail::TensorFile file = detail::load_safetensors(path_);
  file.metadata["format_version"] = "9";
  detail::save_safetensors(path_, file);
  expect_refused("version \"9\"");
  EXPECT_THROW(load_dataset(path_ + ".missing"), FileError);
  EXPECT_THROW(load_dataset(::testing::TempDir()), FileError);
}

// A well-formed cache (checksum right) whose tensors are not shaped for the
// robot it names: its rows would be read as another arm's.
TEST_F(DatasetFile, SizesOfAnotherRobotRefused) {
  const PlanarChain arm = paper_arm(4);
  DatasetOptions o = small(1);
  o.samples = 40;
  o.validation = 5;
  o.test = 5;
  DataSplits d = generate_dataset(arm, JointPrior::paper(4), o);
  d.robot_id = paper_arm(3).id();  // 3 joints named, 4 columns stored
  save_dataset(path_, d);
  expect_refused("expected [3]");
}

// Found by fuzzing (tests/fuzz/crashers/dataset/crash-5ac3641c...): an empty
// split made the reader memcpy into a null pointer; now it is refused.
TEST_F(DatasetFile, EmptySplitRefused) {
  const PlanarChain arm = paper_arm(2);
  DatasetOptions o = small(1);
  o.samples = 10;
  o.validation = 2;
  o.test = 2;
  DataSplits d = generate_dataset(arm, JointPrior::paper(2), o);
  d.train.theta.resize(0, 2);
  d.train.pose.resize(0, 2);
  save_dataset(path_, d);
  expect_refused("holds no samples");
}

TEST(DatasetBytes, DecodeMatchesLoad) {
  const PlanarChain arm = paper_arm(2);
  DatasetOptions o = small(4);
  o.samples = 10;
  o.validation = 2;
  o.test = 3;
  const DataSplits d = generate_dataset(arm, JointPrior::paper(2), o);
  const std::string path = ::testing::TempDir() + "/decode_matches_load.bin";
  save_dataset(path, d);
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  const DataSplits e = decode_dataset(bytes, "memory");
  EXPECT_EQ(bytes_of(e.train.theta), bytes_of(d.train.theta));
  EXPECT_EQ(bytes_of(e.test.pose), bytes_of(d.test.pose));
  EXPECT_EQ(e.validation.size(), 2);
  std::remove(path.c_str());
  try {
    decode_dataset(bytes.substr(0, 20), "memory");
    ADD_FAILURE() << "accepted a truncated buffer";
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), "memory");
  }
}

TEST_F(DatasetFile, LoadOrGenerateReusesOnlyMatchingCache) {
  const PlanarChain arm = paper_arm(4);
  const JointPrior prior = JointPrior::paper(4);
  const DataSplits a = load_or_generate_dataset(path_, arm, prior, small(5));
  const DataSplits b = load_or_generate_dataset(path_, arm, prior, small(5));
  EXPECT_EQ(bytes_of(a.train.theta), bytes_of(b.train.theta));
  // Another seed must not be served from the cache.
  const DataSplits c = load_or_generate_dataset(path_, arm, prior, small(6));
  EXPECT_NE(bytes_of(a.train.theta), bytes_of(c.train.theta));
  EXPECT_EQ(load_dataset(path_).seed, 6u);
}

// A URDF chain's cache: its id ("urdf[...]", the file's hash) cannot
// rebuild the chain, so the cache is read with the robot given. A second
// run reuses it (a valid cache edited in between is served as edited);
// another URDF (the same chain, one comment more: another hash) refuses it
// by name and replaces it.
TEST_F(DatasetFile, UrdfChainCacheReusedOnlyForItsOwnUrdf) {
  const std::string panda_path = std::string(INNIK_SOURCE_DIR) + "/robots/panda.urdf";
  const auto panda = load_urdf(panda_path);
  const JointPrior prior = JointPrior::uniform(panda->lower_limits(), panda->upper_limits());
  DatasetOptions o = small(5);
  DataSplits first = load_or_generate_dataset(path_, *panda, prior, o);
  EXPECT_EQ(load_dataset(path_, *panda).robot_id, panda->id());
  first.train.theta(0, 0) += 0.125;  // still a valid cache of these settings
  save_dataset(path_, first);
  const DataSplits second = load_or_generate_dataset(path_, *panda, prior, o);
  EXPECT_TRUE(bytes_of(second.train.theta) == bytes_of(first.train.theta)) << "not reused";
  EXPECT_EQ(second.prior.kind(), PriorKind::kUniform);

  const std::string other_path = ::testing::TempDir() + "innik_dataset_other_panda.urdf";
  {
    std::ifstream in(panda_path, std::ios::binary);
    std::ofstream out(other_path, std::ios::binary);
    out << in.rdbuf() << "<!-- another file -->\n";
  }
  const auto other = load_urdf(other_path);
  std::remove(other_path.c_str());
  ASSERT_NE(other->id(), panda->id());
  try {
    load_dataset(path_, *other);
    ADD_FAILURE() << "another URDF's cache was accepted";
  } catch (const FileError& e) {
    EXPECT_THAT(e.what(), HasSubstr(panda->id()));
    EXPECT_THAT(e.what(), HasSubstr(other->id()));
  }
  const DataSplits third = load_or_generate_dataset(path_, *other, prior, o);
  EXPECT_TRUE(bytes_of(third.train.theta) != bytes_of(first.train.theta)) << "reused";
  EXPECT_EQ(load_dataset(path_, *other).robot_id, other->id());
  // The id alone still cannot rebuild the chain.
  EXPECT_THROW(load_dataset(path_), FileError);
}

// A file that is not a cache (a model named by mistake) is refused and left
// as it was, never overwritten with a dataset (issue 17, case 2).
TEST_F(DatasetFile, LoadOrGenerateNeverOverwritesAFileThatIsNotACache) {
  const PlanarChain arm = paper_arm(4);
  const JointPrior prior = JointPrior::paper(4);
  const std::string not_a_cache = "a model, say: not a dataset";
  { std::ofstream(path_, std::ios::binary) << not_a_cache; }
  try {
    load_or_generate_dataset(path_, arm, prior, small(5));
    ADD_FAILURE() << "a file that is not a cache was accepted";
  } catch (const FileError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("not overwritten"));
  }
  std::ifstream in(path_, std::ios::binary);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), not_a_cache);
}

}  // namespace
}  // namespace innik
