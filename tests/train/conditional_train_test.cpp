#include "innik/train/conditional_train.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include "expect_invalid.hpp"
#include "innik/nn/conditional_sampling.hpp"
#include "innik/robot/ik_error.hpp"
#include "tiny_conditional.hpp"

namespace innik {
namespace {

const PlanarChain& robot() { return innik::testing::tiny_robot(); }
const DataSplits& data() { return innik::testing::tiny_data(); }

using innik::testing::tiny_conditional_net;
using innik::testing::tiny_conditional_options;

std::string temp_path(const char* name) {
  return ::testing::TempDir() + "/" + name + std::to_string(::getpid());
}

// Samples of an untrained network (θ = z ~ N(0, I)) miss by about the arm's
// size; a second of maximum likelihood on 16000 poses brings them to 0.24
// (measured with these seeds; 0.33 after the first epoch).
TEST(ConditionalTrain, LikelihoodTrainingReachesTheTargets) {
  ConditionalInn<float> net = tiny_conditional_net();
  const RowMatrixXd val = data().validation.pose;
  const double untrained =
      ik_error_stats(robot(), sample_conditional_rows(net, robot(), val, 1.0, 1), val).rmse;
  EXPECT_GT(untrained, 1.0);
  const TrainSummary s = train_conditional(net, robot(), data(), tiny_conditional_options(6), {});
  ASSERT_EQ(s.termination, TrainTermination::kEpochsDone) << s.message;
  ASSERT_EQ(s.history.size(), 6u);
  EXPECT_LT(s.history.back().val_loss, s.initial_val_loss - 3.0);
  EXPECT_LT(s.history.back().val_rmse, 0.3);
  EXPECT_NEAR(s.history.back().val_loss,
              s.history.back().val_parts.latent - s.history.back().val_parts.log_det, 1e-9);
}

TEST(ConditionalTrain, SoftflowTrainsAndNeedsASoftflowNetwork) {
  ConditionalTrainOptions c;
  c.softflow_max = 0.02;
  ConditionalInn<float> plain = tiny_conditional_net(false);
  innik::testing::expect_invalid(
      [&] { train_conditional(plain, robot(), data(), tiny_conditional_options(1), c); }, "softflow_max");
  ConditionalInn<float> net = tiny_conditional_net(true);
  const TrainSummary s = train_conditional(net, robot(), data(), tiny_conditional_options(4), c);
  ASSERT_EQ(s.termination, TrainTermination::kEpochsDone) << s.message;
  EXPECT_LT(s.history.back().val_rmse, 0.3);  // 0.24 measured
}

// Stopped after epoch 1 and resumed from its checkpoint, a run ends on the
// weights of an uninterrupted one, bit for bit.
TEST(ConditionalTrain, ResumedRunEqualsUninterruptedRun) {
  ConditionalInn<float> whole = tiny_conditional_net();
  train_conditional(whole, robot(), data(), tiny_conditional_options(2), {});
  const std::string ckpt = temp_path("cond_ckpt");
  ConditionalInn<float> part = tiny_conditional_net();
  TrainOptions o = tiny_conditional_options(2);
  o.checkpoint_path = ckpt;
  o.on_epoch = [](const EpochReport&) { return false; };
  const TrainSummary first = train_conditional(part, robot(), data(), o, {});
  ASSERT_EQ(first.termination, TrainTermination::kStopped);
  ConditionalInn<float> resumed = tiny_conditional_net();
  TrainOptions r = tiny_conditional_options(2);
  r.resume_from = ckpt;
  const TrainSummary second = train_conditional(resumed, robot(), data(), r, {});
  EXPECT_EQ(second.history.size(), 2u);
  EXPECT_EQ(resumed.params(), whole.params());
  TrainOptions other = tiny_conditional_options(3);
  other.resume_from = ckpt;
  innik::testing::expect_invalid([&] { train_conditional(resumed, robot(), data(), other, {}); },
                                 "resume");
  std::remove(ckpt.c_str());
}

}  // namespace
}  // namespace innik
