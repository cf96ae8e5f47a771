// The small training runs of the train() tests (tests/train/train*_test.cpp):
// network and options that train in seconds on tiny_training_data.hpp's
// dataset, checkpoint files that clean up, and exact comparisons of runs.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "innik/train/train.hpp"
#include "tiny_training_data.hpp"

namespace innik::testing {

// All tests share one small dataset of the paper's 4-joint planar arm:
// 2·10^4 samples, 2000 for validation and 2000 for test, 16000 to train on.
inline const PlanarChain& robot() { return tiny_robot(); }
inline const DataSplits& data() { return tiny_data(); }

inline constexpr Eigen::Index kTrainSize = 16000;

inline InnConfig tiny_config(std::uint64_t seed = 7) {
  InnConfig c;
  c.dim = 4;
  c.blocks = 2;
  c.hidden = 32;
  c.hidden_layers = 2;
  c.seed = seed;
  return c;
}

// Ex-post weights 1, 1 plus the reconstruction term, lr 1e-3 (cosine),
// batch 200: 80 steps per epoch.
inline TrainOptions tiny_options(int epochs, std::uint64_t seed = 7) {
  TrainOptions o;
  o.weights.supervised = 1;
  o.weights.latent = 1;
  o.weights.reconstruction = 1;
  o.weights.log_det = 0;
  o.epochs = epochs;
  o.batch = 200;
  o.schedule.lr = 1e-3;
  o.seed = seed;
  o.threads = 1;
  o.validation_samples = 2000;
  return o;
}

// A unique file name under the test temp dir, removed (with any temporary
// siblings of an atomic write) when the test ends.
class TempFile {
 public:
  explicit TempFile(const std::string& tag) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = ::testing::TempDir() + "innik_train_" + info->test_suite_name() + "_" + info->name() +
            "_" + tag + "_" + std::to_string(::getpid()) + ".ckpt";
    std::remove(path_.c_str());
  }
  ~TempFile() { std::remove(path_.c_str()); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

inline bool same_bits(const Vec<float>& a, const Vec<float>& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(float) * std::size_t(a.size())) == 0;
}

// The deterministic parts of two histories agree exactly (wall times and
// speeds are left out: they differ from run to run).
inline void expect_same_history(const std::vector<EpochReport>& a,
                                const std::vector<EpochReport>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE("epoch index " + std::to_string(i));
    EXPECT_EQ(a[i].epoch, b[i].epoch);
    EXPECT_EQ(a[i].step, b[i].step);
    EXPECT_EQ(a[i].train_loss, b[i].train_loss);
    EXPECT_EQ(a[i].val_loss, b[i].val_loss);
    EXPECT_EQ(a[i].val_rmse, b[i].val_rmse);
    EXPECT_EQ(a[i].val_parts.supervised, b[i].val_parts.supervised);
    EXPECT_EQ(a[i].val_parts.latent, b[i].val_parts.latent);
    EXPECT_EQ(a[i].val_parts.reconstruction, b[i].val_parts.reconstruction);
    EXPECT_EQ(a[i].lr, b[i].lr);
  }
}

}  // namespace innik::testing
