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
// size; a second of maximum likelihood on 16000 poses brings them to 0.22
// (measured with these seeds; 0.32 after the first epoch).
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
      [&] { train_conditional(plain, robot(), data(), tiny_conditional_options(1), c); },
      "softflow_max");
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

// Batches of 300 are cut into 4 chunks whose gradients add in chunk order:
// 1, 2 and 3 threads end an epoch on the same weights, bit for bit, and a
// second 2-thread run on the first one's.
TEST(ConditionalTrain, WeightsAreBitIdenticalForAnyThreadCount) {
  auto run = [](int threads) {
    ConditionalInn<float> net = tiny_conditional_net();
    TrainOptions o = tiny_conditional_options(1);
    o.batch = 300;
    o.threads = threads;
    const TrainSummary s = train_conditional(net, robot(), data(), o, {});
    EXPECT_EQ(s.termination, TrainTermination::kEpochsDone) << s.message;
    return net.params();
  };
  const Vec<float> two = run(2);
  EXPECT_NE(two, tiny_conditional_net().params());  // it trained
  EXPECT_EQ(run(2), two);
  EXPECT_EQ(run(1), two);
  EXPECT_EQ(run(3), two);
}

// Fresh rows: the data's prior (here N(0, 0.5²) per joint) with their poses,
// new for each epoch, the same for a seed and epoch on any thread count.
TEST(FreshData, EachEpochDrawsNewRowsFromThePrior) {
  const Dataset e0 = fresh_training_rows(robot(), data(), 5, 0, 1);
  ASSERT_EQ(e0.size(), data().train.size());
  EXPECT_EQ(fresh_training_rows(robot(), data(), 5, 0, 2).theta, e0.theta);
  const Dataset e1 = fresh_training_rows(robot(), data(), 5, 1, 1);
  EXPECT_GT((e1.theta - e0.theta).rowwise().norm().minCoeff(), 0);
  EXPECT_GT((e0.theta - data().train.theta).rowwise().norm().minCoeff(), 0);
  const Eigen::VectorXd std =
      ((e0.theta.rowwise() - e0.theta.colwise().mean()).colwise().squaredNorm() / e0.size())
          .cwiseSqrt();
  EXPECT_LT((std.array() - 0.5).abs().maxCoeff(), 0.02);
  Eigen::Vector2d pose;
  robot().evaluate(e1.theta.row(7).data(), pose.data(), nullptr);
  EXPECT_EQ(pose, e1.pose.row(7).transpose());
}

// Trained on fresh rows, the network learns as on the fixed set (RMSE 0.273
// after 3 epochs, the fixed set's 0.275: measured with these seeds), ends
// elsewhere than the fixed set's run, on the same
// weights for 1 and 2 threads, and resumed after epoch 1 on an
// uninterrupted run's weights.
TEST(ConditionalTrain, FreshDataLearnsReproduciblyAndResumes) {
  ConditionalTrainOptions fresh;
  fresh.fresh_data = true;
  ConditionalInn<float> whole = tiny_conditional_net();
  const TrainSummary s =
      train_conditional(whole, robot(), data(), tiny_conditional_options(3), fresh);
  ASSERT_EQ(s.termination, TrainTermination::kEpochsDone) << s.message;
  EXPECT_LT(s.history.back().val_rmse, 0.3);
  ConditionalInn<float> fixed = tiny_conditional_net();
  train_conditional(fixed, robot(), data(), tiny_conditional_options(3), {});
  EXPECT_NE(fixed.params(), whole.params());
  ConditionalInn<float> two = tiny_conditional_net();
  TrainOptions t = tiny_conditional_options(3);
  t.threads = 2;
  train_conditional(two, robot(), data(), t, fresh);
  EXPECT_EQ(two.params(), whole.params());

  const std::string ckpt = temp_path("fresh_ckpt");
  ConditionalInn<float> part = tiny_conditional_net();
  TrainOptions o = tiny_conditional_options(3);
  o.checkpoint_path = ckpt;
  o.on_epoch = [](const EpochReport&) { return false; };
  ASSERT_EQ(train_conditional(part, robot(), data(), o, fresh).termination,
            TrainTermination::kStopped);
  ConditionalInn<float> resumed = tiny_conditional_net();
  TrainOptions r = tiny_conditional_options(3);
  r.resume_from = ckpt;
  train_conditional(resumed, robot(), data(), r, fresh);
  EXPECT_EQ(resumed.params(), whole.params());
  std::remove(ckpt.c_str());
  fresh.resample = true;
  innik::testing::expect_invalid(
      [&] { train_conditional(resumed, robot(), data(), tiny_conditional_options(1), fresh); },
      "fresh_data");
}

}  // namespace
}  // namespace innik
