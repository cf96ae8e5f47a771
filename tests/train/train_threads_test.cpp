// train() with --threads: the data-parallel passes give bit-identical runs
// for a given seed and thread count, and runs close to the one-thread run
// (they differ only by the rounding of split sums). Both methods.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "innik/train/train.hpp"
#include "tiny_training_data.hpp"

namespace innik {
namespace {

InnConfig tiny_config() {
  InnConfig c;
  c.dim = 4;
  c.blocks = 2;
  c.hidden = 32;
  c.seed = 7;
  return c;
}

// One epoch of 80 batches of 200 rows: each pass splits into 2 parts.
TrainOptions options(TrainMethod method, int threads) {
  TrainOptions o;
  o.method = method;
  o.weights.reconstruction = 1;
  o.weights.cycle = 1;
  o.bidirectional.w_reconstruction = 1;
  o.epochs = 1;
  o.batch = 200;
  o.schedule.lr = 1e-3;
  o.seed = 3;
  o.threads = threads;
  o.validation_samples = 1000;
  return o;
}

struct Run {
  Vec<float> params;
  TrainSummary summary;
};

Run train_tiny(TrainMethod method, int threads) {
  Inn<float> inn(tiny_config());
  Run r;
  r.summary = train(inn, testing::tiny_robot(), testing::tiny_data(), options(method, threads));
  r.params = inn.params();
  return r;
}

bool same_bits(const Vec<float>& a, const Vec<float>& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(float) * std::size_t(a.size())) == 0;
}

void check(TrainMethod method) {
  const Run one = train_tiny(method, 1);
  const Run two_a = train_tiny(method, 2), two_b = train_tiny(method, 2);
  ASSERT_EQ(one.summary.termination, TrainTermination::kEpochsDone);
  ASSERT_EQ(two_a.summary.termination, TrainTermination::kEpochsDone);
  EXPECT_TRUE(same_bits(two_a.params, two_b.params)) << "2 threads are not reproducible";
  EXPECT_EQ(two_a.summary.history.back().val_loss, two_b.summary.history.back().val_loss);
  // Training moved the weights, and the 2-thread run went where 1 went.
  Inn<float> start(tiny_config());
  const double moved = (one.params - start.params()).norm();
  const double apart = (two_a.params - one.params).norm();
  EXPECT_GT(moved, 0.1);
  EXPECT_LT(apart, 1e-2 * moved) << "moved " << moved << ", 1 vs 2 threads " << apart;
  const double l1 = one.summary.history.back().val_loss;
  const double l2 = two_a.summary.history.back().val_loss;
  EXPECT_NEAR(l2, l1, 1e-2 * std::abs(l1));
}

TEST(TrainThreads, ExPostTwoThreadsReproducibleAndCloseToOne) { check(TrainMethod::kExPost); }
TEST(TrainThreads, BidirectionalTwoThreadsReproducibleAndCloseToOne) {
  check(TrainMethod::kBidirectional);
}

}  // namespace
}  // namespace innik
