#include "innik/train/nlopt_optimizer.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "gradient_checker.hpp"
#include "innik/data/dataset.hpp"
#include "innik/train/losses.hpp"
#include "innik/train/train.hpp"
#include "row_quadratic.hpp"
#include "tiny_training_data.hpp"

namespace innik {
namespace {

using ::testing::HasSubstr;

// The train tests' setting: the paper's 4-joint arm, 2·10^4 samples (2000
// validation, 2000 test, 16000 to train on), a tiny INN (hidden 32, 2 blocks).
const PlanarChain& robot() { return innik::testing::tiny_robot(); }
const DataSplits& data() { return innik::testing::tiny_data(); }

InnConfig tiny_config(int hidden = 32) {
  InnConfig c;
  c.dim = 4;
  c.blocks = 2;
  c.hidden = hidden;
  c.hidden_layers = 2;
  c.seed = 7;
  return c;
}

ExPostLossWeights tiny_weights() {
  ExPostLossWeights w;
  w.supervised = 1;
  w.latent = 1;
  w.reconstruction = 1;
  w.log_det = 0;
  return w;
}

TrainOptions nlopt_options(int rounds, int max_evaluations) {
  TrainOptions o;
  o.weights = tiny_weights();
  o.optimizer = TrainOptimizer::kNlopt;
  o.nlopt.algorithm = NloptAlgorithm::kLbfgs;
  o.nlopt.batch = 4000;
  o.nlopt.max_evaluations = max_evaluations;
  o.nlopt_rounds = rounds;
  o.batch = 500;
  o.seed = 7;
  o.threads = 1;
  o.validation_samples = 2000;
  return o;
}

// The validation loss of the untrained net, as train() computes it (a mean
// per sample, so one batch of the whole split gives the same value).
double initial_validation_loss(const Inn<float>& inn) {
  const RowMat<float> theta = data().validation.theta.cast<float>();
  const RowMat<float> pose = data().validation.pose.cast<float>();
  ExPostLossWorkspace<float> ws;
  return expost_loss<float>(inn, theta, pose, tiny_weights(), ws, nullptr, &robot()).total;
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::path(::testing::TempDir()) / name).string();
}

TEST(NloptTrain, LbfgsAtLeastHalvesTheValidationLoss) {
  Inn<float> inn(tiny_config());
  const double before = initial_validation_loss(inn);
  const TrainSummary s = train(inn, robot(), data(), nlopt_options(3, 60));
  ASSERT_EQ(s.history.size(), 3u) << s.message;
  EXPECT_THAT(s.message, HasSubstr("LD_lbfgs"));
  for (const auto& r : s.history) EXPECT_TRUE(std::isfinite(r.val_loss));
  EXPECT_LT(s.history.back().val_loss, 0.5 * before)
      << "before " << before << ", after " << s.history.back().val_loss << "; " << s.message;
  EXPECT_GT(s.steps, 0);
  EXPECT_EQ(s.samples_seen, s.steps * 4000);
  EXPECT_NEAR(s.initial_val_loss, before, 1e-4 * before);
  // --json: one entry per round with val_loss, termination names the reason.
  const auto j = nlohmann::json::parse(to_json(s));
  EXPECT_EQ(j["history"].size(), 3u);
  EXPECT_TRUE(j["history"][0].contains("val_loss"));
  EXPECT_EQ(j["termination"], train_termination_name(s.termination));
}

TEST(NloptTrain, ACapOnEvaluationsReportsMaxEvaluations) {
  Inn<float> inn(tiny_config());
  TrainOptions o = nlopt_options(1, 5);
  o.nlopt.ftol_rel = 0;
  const TrainSummary s = train(inn, robot(), data(), o);
  EXPECT_EQ(s.termination, TrainTermination::kMaxEvaluations) << s.message;
  EXPECT_EQ(s.steps, 5);
  EXPECT_THAT(s.message, HasSubstr("NLOPT_MAXEVAL_REACHED"));
  EXPECT_STREQ(train_termination_name(s.termination), "max-evaluations");
}

TEST(NloptTrain, AStopFlagSetBeforeForceStopsAndCheckpoints) {
  Inn<float> inn(tiny_config());
  const Vec<float> start = inn.params();
  std::atomic<bool> stop{true};
  TrainOptions o = nlopt_options(2, 50);
  o.stop = &stop;
  o.checkpoint_path = temp_path("nlopt_forced.ckpt");
  std::filesystem::remove(o.checkpoint_path);
  const TrainSummary s = train(inn, robot(), data(), o);
  EXPECT_EQ(s.termination, TrainTermination::kForcedStop) << s.message;
  EXPECT_THAT(s.message, HasSubstr("stop requested"));
  EXPECT_EQ(s.steps, 1);  // NLopt stops after the evaluation that saw the flag
  EXPECT_TRUE(s.history.empty());
  EXPECT_EQ(s.checkpoint, o.checkpoint_path);
  EXPECT_TRUE(std::filesystem::exists(o.checkpoint_path));
  EXPECT_TRUE(inn.params() == start);  // the only point evaluated
  std::filesystem::remove(o.checkpoint_path);
}

TEST(NloptTrain, AStopFlagSetInTheCallbackForceStopsTheNextRound) {
  Inn<float> inn(tiny_config());
  std::atomic<bool> stop{false};
  TrainOptions o = nlopt_options(3, 10);
  o.stop = &stop;
  o.on_epoch = [&](const EpochReport&) {
    stop = true;
    return true;
  };
  const TrainSummary s = train(inn, robot(), data(), o);
  EXPECT_EQ(s.termination, TrainTermination::kForcedStop) << s.message;
  EXPECT_EQ(s.history.size(), 1u);
  EXPECT_TRUE(inn.params().allFinite());
}

// A forced stop checkpoints; resuming redoes the interrupted round from the
// best weights found and ends where an uninterrupted run ends.
TEST(NloptTrain, AForcedStopResumesToTheUninterruptedResult) {
  Inn<float> straight(tiny_config());
  const TrainSummary full = train(straight, robot(), data(), nlopt_options(2, 10));
  ASSERT_EQ(full.history.size(), 2u) << full.message;

  Inn<float> inn(tiny_config());
  std::atomic<bool> stop{false};
  TrainOptions o = nlopt_options(2, 10);
  o.stop = &stop;
  o.on_epoch = [&](const EpochReport&) {
    stop = true;
    return true;
  };
  o.checkpoint_path = temp_path("nlopt_resume.ckpt");
  const TrainSummary first = train(inn, robot(), data(), o);
  ASSERT_EQ(first.termination, TrainTermination::kForcedStop) << first.message;
  TrainOptions again = nlopt_options(2, 10);
  again.resume_from = o.checkpoint_path;
  Inn<float> resumed(tiny_config());
  const TrainSummary rest = train(resumed, robot(), data(), again);
  std::filesystem::remove(o.checkpoint_path);
  ASSERT_EQ(rest.history.size(), 2u) << rest.message;
  EXPECT_EQ(rest.history[1].val_loss, full.history[1].val_loss);
  EXPECT_TRUE(resumed.params() == straight.params());
}

TEST(NloptTrain, AdamThenNloptRunsBothPhases) {
  Inn<float> inn(tiny_config());
  TrainOptions o = nlopt_options(1, 10);
  o.optimizer = TrainOptimizer::kAdamThenNlopt;
  o.epochs = 1;
  o.batch = 200;
  const TrainSummary s = train(inn, robot(), data(), o);
  ASSERT_EQ(s.history.size(), 2u) << s.message;
  EXPECT_GT(s.history[0].lr, 0);  // the Adam epoch
  EXPECT_EQ(s.history[1].lr, 0);  // the NLopt round
  // 80 Adam steps, then NLopt's evaluations: at most max_evaluations, plus
  // one where L-BFGS (Luksan's) checks the count only between line-search
  // steps (measured: 10 with one shuffle stream, 11 with another).
  EXPECT_GE(s.steps, 16000 / 200 + 1);
  EXPECT_LE(s.steps, 16000 / 200 + 11);
  EXPECT_LE(s.history[1].val_loss, s.history[0].val_loss * 1.05);
}

TEST(NloptTrain, EveryAlgorithmRunsAndLowersTheLoss) {
  for (NloptAlgorithm a : {NloptAlgorithm::kLbfgs, NloptAlgorithm::kMma, NloptAlgorithm::kCcsaq,
                           NloptAlgorithm::kTnewton, NloptAlgorithm::kVar2}) {
    SCOPED_TRACE(nlopt_algorithm_name(a));
    Inn<float> inn(tiny_config());
    const double before = initial_validation_loss(inn);
    TrainOptions o = nlopt_options(1, 15);
    o.nlopt.algorithm = a;
    o.nlopt.batch = 2000;
    const TrainSummary s = train(inn, robot(), data(), o);
    ASSERT_EQ(s.history.size(), 1u) << s.message;
    EXPECT_NE(s.termination, TrainTermination::kFailure) << s.message;
    EXPECT_LT(s.history[0].val_loss, before) << s.message;
  }
}

TEST(NloptTrain, SlsqpIsRefusedForABigNet) {
  Inn<float> inn(tiny_config(64));
  ASSERT_GT(inn.num_params(), kSlsqpMaxParams);
  TrainOptions o = nlopt_options(1, 5);
  o.nlopt.algorithm = NloptAlgorithm::kSlsqp;
  try {
    train(inn, robot(), data(), o);
    FAIL() << "SLSQP was not refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("LD_SLSQP"));
    EXPECT_THAT(e.what(), HasSubstr("O(n^2) memory"));
  }
  EXPECT_NO_THROW(check_nlopt_size(NloptAlgorithm::kSlsqp, kSlsqpMaxParams));
  EXPECT_NO_THROW(check_nlopt_size(NloptAlgorithm::kLbfgs, 100000000));
}

TEST(NloptTrain, InvalidOptionsAreRefused) {
  Inn<float> inn(tiny_config());
  TrainOptions o = nlopt_options(0, 5);
  std::string why;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_THAT(why, HasSubstr("nlopt_rounds"));
  o = nlopt_options(1, 0);
  o.nlopt.ftol_rel = 0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_THAT(why, HasSubstr("stopping criterion"));
  EXPECT_THROW(nlopt_algorithm_from_name("bfgs"), std::invalid_argument);
  EXPECT_EQ(nlopt_algorithm_from_name("tnewton"), NloptAlgorithm::kTnewton);
}

// The objective wrapper in double: a small INN with random (non-identity)
// weights and the ex-post loss on 4 samples. The gradient NLopt receives is
// our backward pass's, entry for entry, and matches central differences of
// the wrapper's own value.
TEST(NloptObjectiveTest, GradientEqualsOursAndCentralDifferences) {
  // The losses tests' problem (seeds chosen there so that no subnet ReLU
  // switches within the difference step).
  InnConfig c = tiny_config(8);
  c.blocks = 3;
  c.seed = 3;
  Inn<double> inn(c);
  Rng rng(21);
  for (Eigen::Index i = 0; i < inn.num_params(); ++i) inn.params()[i] = 0.2 * rng.normal();
  RowMat<double> theta(4, 4);
  for (Eigen::Index i = 0; i < theta.size(); ++i) theta.data()[i] = 0.5 * rng.normal();
  const RowMat<double> pose = robot().forward_batch(theta);
  ExPostLossWorkspace<double> ws;
  NloptObjective<double> objective(inn.params(), [&](double* g) {
    return expost_loss<double>(inn, theta, pose, tiny_weights(), ws, g, &robot()).total;
  });
  const Eigen::VectorXd x = inn.params();
  Eigen::VectorXd handed(x.size());
  const double f = objective(x.data(), handed.data());

  Vec<double> ours = Vec<double>::Zero(x.size());
  inn.params() = x;
  ExPostLossWorkspace<double> ws2;
  const double f2 =
      expost_loss<double>(inn, theta, pose, tiny_weights(), ws2, ours.data(), &robot()).total;
  EXPECT_EQ(f, f2);
  EXPECT_TRUE(handed == ours);
  EXPECT_GT(handed.norm(), 0);

  const auto check = testing::check_gradient(
      [&](const Eigen::VectorXd& p) { return objective(p.data(), nullptr); }, x, handed, 1e-4, 1e-4,
      1500);
  EXPECT_LT(check.max_relative_error, 1e-6) << check.report();
}

// In float, as train() runs it: the handed gradient is our float gradient
// converted exactly to double, and the wrapper leaves the parameters at x.
TEST(NloptObjectiveTest, FloatWrapperHandsOverOurGradientExactly) {
  Inn<float> inn(tiny_config());
  Rng rng(4);
  for (Eigen::Index i = 0; i < inn.num_params(); ++i) inn.params()[i] = float(0.1 * rng.normal());
  const RowMat<float> theta = data().train.theta.topRows(64).cast<float>();
  const RowMat<float> pose = data().train.pose.topRows(64).cast<float>();
  ExPostLossWorkspace<float> ws;
  NloptObjective<float> objective(inn.params(), [&](float* g) {
    return expost_loss<float>(inn, theta, pose, tiny_weights(), ws, g, &robot()).total;
  });
  const Vec<float> p0 = inn.params();
  const Eigen::VectorXd x = p0.cast<double>();
  Eigen::VectorXd handed(x.size());
  objective(x.data(), handed.data());
  EXPECT_TRUE(inn.params() == p0);
  Vec<float> ours = Vec<float>::Zero(x.size());
  ExPostLossWorkspace<float> ws2;
  expost_loss<float>(inn, theta, pose, tiny_weights(), ws2, ours.data(), &robot());
  EXPECT_TRUE(handed == ours.cast<double>());
  EXPECT_EQ(objective.evaluations(), 1);
  EXPECT_TRUE(objective.has_best());
}

// run_nlopt on the double wrapper: L-BFGS lowers the loss and reports its
// result code; an objective that throws is a failure with its message.
TEST(NloptObjectiveTest, RunNloptReportsResultsAndExceptions) {
  Vec<double> params = Vec<double>::Constant(5, 3.0);
  NloptObjective<double> quadratic(params, [&](double* g) {
    if (g)
      for (int i = 0; i < 5; ++i) g[i] += 2 * (params[i] - i);
    double f = 0;
    for (int i = 0; i < 5; ++i) f += (params[i] - i) * (params[i] - i);
    return f;
  });
  NloptOptions o;
  o.max_evaluations = 200;
  o.ftol_rel = 1e-12;
  const NloptRunResult r = run_nlopt(quadratic, o);
  EXPECT_NE(r.status, NloptStatus::kFailure) << r.message;
  EXPECT_LT(r.value, 1e-8) << r.message;
  EXPECT_NEAR(params[4], 4.0, 1e-4);

  Vec<double> q = Vec<double>::Zero(3);
  NloptObjective<double> thrower(q, [](double*) -> double { throw std::runtime_error("boom"); });
  const NloptRunResult t = run_nlopt(thrower, o);
  EXPECT_EQ(t.status, NloptStatus::kFailure);
  EXPECT_THAT(t.message, HasSubstr("boom"));
  EXPECT_TRUE(t.fatal);
  EXPECT_FALSE(r.fatal);
}

TEST(NloptOptimizerTest, ARoundMinimisesItsChunkWithExactGradients) {
  // N = 1000 rows, chunk 1000: the round's minimiser is the rows' mean.
  innik::testing::RowQuadratic f(5, 1000);
  NloptOptions o;
  o.batch = 0;
  o.max_evaluations = 200;
  o.ftol_rel = 1e-12;
  NloptOptimizer opt(o, 5, 100);
  EXPECT_EQ(opt.name(), "nlopt:lbfgs");
  const EpochOutcome out = opt.run_epoch(f, EpochControl{});
  EXPECT_TRUE(out.complete) << out.message;
  EXPECT_TRUE(f.any_exact);  // line searches get the exact gradient
  EXPECT_TRUE(out.end == TrainTermination::kConvergedFtol ||
              out.end == TrainTermination::kConverged ||
              out.end == TrainTermination::kConvergedXtol)
      << train_termination_name(out.end) << ": " << out.message;
  EXPECT_EQ(out.samples, out.steps * 1000);
  const Eigen::VectorXd target = f.minimiser();
  for (int j = 0; j < 5; ++j) EXPECT_NEAR(f.params()[j], target[j], 1e-5) << j;
  EXPECT_NO_THROW(opt.load_state(opt.save_state()));
  OptimizerState junk;
  junk.values["x"] = "1";
  EXPECT_THROW(opt.load_state(junk), std::invalid_argument);
}

// An objective whose every value is NaN: nothing to continue from.
class NanObjective final : public TrainingObjective {
 public:
  Vec<float>& params() override { return p_; }
  Eigen::Index num_samples() const override { return 10; }
  double loss(const std::int64_t*, Eigen::Index, std::uint64_t, std::int64_t, bool,
              float*) override {
    return std::numeric_limits<double>::quiet_NaN();
  }

 private:
  Vec<float> p_ = Vec<float>::Ones(3);
};

TEST(NloptOptimizerTest, ResultCodesMapToTerminations) {
  innik::testing::RowQuadratic f(5, 1000);
  NloptOptions capped;
  capped.batch = 300;
  capped.max_evaluations = 2;  // L-BFGS solves this quadratic in 3
  const EpochOutcome out = NloptOptimizer(capped, 5, 100).run_epoch(f, EpochControl{});
  EXPECT_TRUE(out.complete);
  EXPECT_EQ(out.end, TrainTermination::kMaxEvaluations) << out.message;
  EXPECT_EQ(out.steps, 2);
  EXPECT_EQ(out.samples, 600);

  std::atomic<bool> stop{true};
  EpochControl c;
  c.stop = &stop;
  const EpochOutcome stopped = NloptOptimizer(capped, 5, 100).run_epoch(f, c);
  EXPECT_FALSE(stopped.complete);
  EXPECT_EQ(stopped.end, TrainTermination::kForcedStop) << stopped.message;

  NanObjective nan;
  const EpochOutcome failed = NloptOptimizer(capped, 3, 100).run_epoch(nan, EpochControl{});
  EXPECT_FALSE(failed.complete);
  EXPECT_EQ(failed.end, TrainTermination::kFailure) << failed.message;
  EXPECT_THAT(failed.message, HasSubstr("no finite objective value"));
  EXPECT_EQ(nan.params(), Vec<float>::Ones(3));  // left as it was
}

TEST(NloptTrain, TheCycleTermTrainsWithItsExactGradient) {
  Inn<float> inn(tiny_config());
  TrainOptions o = nlopt_options(1, 40);
  o.weights.cycle = 1;
  const TrainSummary s = train(inn, robot(), data(), o);
  ASSERT_EQ(s.history.size(), 1u) << s.message;
  EXPECT_NE(s.termination, TrainTermination::kFailure) << s.message;
  EXPECT_GT(s.history[0].val_parts.cycle, 0);
  EXPECT_LT(s.history[0].val_loss, 0.5 * s.initial_val_loss) << s.message;
}

}  // namespace
}  // namespace innik
