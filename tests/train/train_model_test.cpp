// train_model: the whole training pipeline from code, the one innik train
// runs (the same file for the same options).
#include "innik/train/train_model.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "core/safetensors.hpp"
#include "expect_invalid.hpp"
#include "innik/robot/prior.hpp"
#include "shipped_robot.hpp"

namespace innik {
namespace {

using testing::expect_invalid;

std::shared_ptr<const Robot> planar4() { return std::make_shared<PlanarChain>(paper_arm(4)); }

// A tiny run: 8000 training rows, 80 steps per epoch, well under a second.
TrainModelOptions tiny(const std::string& recipe, int epochs) {
  TrainModelOptions o;
  o.recipe = recipe;
  o.train = recipe_train_options(recipe);
  o.train.epochs = epochs;
  o.train.batch = 100;
  o.train.seed = 7;
  o.samples = 10000;
  o.seed = 7;
  o.hidden = 32;
  o.blocks = 3;
  return o;
}

TEST(TrainModel, ExPostPlanarLearnsTheArm) {
  const TrainedModel t = train_model(planar4(), tiny("expost", 8));
  ASSERT_TRUE(t.model);
  EXPECT_EQ(t.summary.termination, TrainTermination::kEpochsDone);
  ASSERT_EQ(t.summary.history.size(), 8u);
  // Measured: val RMSE 0.22 (0.45 after the first epoch), val loss 0.52
  // from 16.4 untrained; the margins leave room for other compilers and
  // BLAS builds, not for a run that stopped learning.
  EXPECT_LT(t.summary.history.back().val_rmse, 0.3);
  EXPECT_LT(t.summary.history.back().val_loss, 1.0);
  EXPECT_EQ(t.model->provenance().method, "expost");
  ASSERT_TRUE(t.model->provenance().dataset);
  EXPECT_EQ(t.model->provenance().dataset->validation, 1000);
  EXPECT_EQ(t.model->prior().kind(), PriorKind::kGaussian);  // the planar arm's default
  EXPECT_THAT(t.model->provenance().recipe_json, ::testing::HasSubstr("\"density\":\"gaussian\""));
}

TEST(TrainModel, ConditionalPlanarLearnsTheArm) {
  const TrainedModel t = train_model(planar4(), tiny("conditional", 8));
  ASSERT_TRUE(t.model);
  ASSERT_TRUE(t.model->conditional());
  ASSERT_EQ(t.summary.history.size(), 8u);
  // Measured: val NLL -5.14 from 0.50 untrained, val RMSE 0.26 (0.56 after
  // the first epoch; one unrefined τ = 1 sample per pose).
  EXPECT_LT(t.summary.history.back().val_loss, -4.0);
  EXPECT_LT(t.summary.history.back().val_rmse, 0.35);
  EXPECT_EQ(t.model->provenance().method, "conditional");
}

TEST(TrainModel, ProgressEachEpochAndFalseStops) {
  TrainModelOptions o = tiny("expost-literal", 4);
  int started = 0;
  o.on_start = [&](const TrainPlan& p) {
    ++started;
    EXPECT_EQ(p.width, 4);
    EXPECT_EQ(p.training_samples, 8000);
    EXPECT_EQ(p.epochs, 4);
  };
  std::vector<int> epochs;
  const TrainedModel all = train_model(planar4(), o, [&](const EpochReport& r) {
    epochs.push_back(r.epoch);
    return true;
  });
  EXPECT_EQ(started, 1);
  EXPECT_EQ(epochs, (std::vector<int>{1, 2, 3, 4}));
  ASSERT_TRUE(all.model);

  epochs.clear();
  const TrainedModel cut = train_model(planar4(), o, [&](const EpochReport& r) {
    epochs.push_back(r.epoch);
    return r.epoch < 2;
  });
  EXPECT_EQ(epochs, (std::vector<int>{1, 2}));
  EXPECT_EQ(cut.summary.termination, TrainTermination::kStopped);
  EXPECT_FALSE(cut.model);  // a stopped run keeps no weights
}

TEST(TrainModel, BadOptionsNameTheField) {
  const auto refused = [](TrainModelOptions o, const std::string& field,
                          std::shared_ptr<const Robot> robot = planar4()) {
    expect_invalid([&] { train_model(robot, o); }, field);
  };
  TrainModelOptions o = tiny("expost", 1);
  o.recipe = "magic";
  refused(o, "recipe");
  expect_invalid([] { recipe_train_options("magic"); }, "recipe");
  o = tiny("expost", 1);
  o.samples = 10;
  refused(o, "samples");
  o = tiny("expost", 1);
  o.density = "lumpy";
  refused(o, "density");
  o = tiny("expost", 1);
  o.train.epochs = 0;
  refused(o, "epochs");
  o = tiny("expost", 1);
  o.prior = "wide";
  refused(o, "prior");
  o = tiny("expost", 1);
  o.prior = "uniform";  // a planar arm has no joint limits
  refused(o, "prior");
  o = tiny("expost", 1);
  o.width = 2;  // the pose alone fills it
  refused(o, "width");
  o = tiny("expost", 1);
  o.recipe = "bidirectional";  // with ex-post training options
  refused(o, "train.method");
  o = tiny("conditional", 1);
  set_optimizer_spec("nlopt:lbfgs", o.train);
  refused(o, "optimizer");
  o = tiny("conditional", 1);
  o.fresh_data = o.resample = true;
  refused(o, "fresh_data");
  o = tiny("conditional", 1);
  o.resample = true;
  o.resample_cap = 0.5;
  refused(o, "resample_cap");
  refused(tiny("expost", 1), "robot", nullptr);
  TrainOptions t;
  expect_invalid([&] { set_optimizer_spec("sgd", t); }, "optimizer");
  std::string why;
  o = tiny("expost", 1);
  o.softflow = -1;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("softflow"));
}

TEST(TrainModel, PriorPolicyPerRobotKind) {
  const JointPrior planar = default_prior(*planar4());
  EXPECT_EQ(planar.kind(), PriorKind::kGaussian);
  EXPECT_DOUBLE_EQ(planar.std()(0), 0.5);
  EXPECT_FALSE(planar.has_limits());
  const std::shared_ptr<const SpatialChain> panda = testing::shipped_robot("panda");
  const JointPrior uniform = default_prior(*panda);
  EXPECT_EQ(uniform.kind(), PriorKind::kUniform);
  EXPECT_EQ(uniform.lower(), panda->lower_limits());
  const JointPrior gaussian = prior_for("gaussian", *panda);  // truncated to the limits
  EXPECT_EQ(gaussian.kind(), PriorKind::kGaussian);
  EXPECT_TRUE(gaussian.has_limits());
}

#ifdef INNIK_CLI_PATH
// innik train with the same options writes the same file: every tensor and
// every metadata entry but the summary (its timings).
TEST(TrainModel, SameFileAsTheCli) {
  for (const std::string recipe : {"expost", "conditional"}) {
    SCOPED_TRACE(recipe);
    const std::string dir = ::testing::TempDir();
    const std::string cli = dir + "/train_model_cli.innik", lib = dir + "/train_model_lib.innik";
    const std::string checkpoint = cli + ".ckpt";  // the CLI's default, in the recipe
    std::remove(cli.c_str());
    std::remove(checkpoint.c_str());
    const std::string command = std::string(INNIK_CLI_PATH) + " train --method " + recipe +
                                " --dof 4 --hidden 32 --blocks 3 --samples 10000 --epochs 8"
                                " --batch 100 --seed 7 --quiet --out " +
                                cli;
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    TrainModelOptions o = tiny(recipe, 8);
    o.train.checkpoint_path = checkpoint;
    const TrainedModel t = train_model(planar4(), o);
    ASSERT_TRUE(t.model);
    save_model(lib, *t.model);
    detail::TensorFile a = detail::load_safetensors(cli), b = detail::load_safetensors(lib);
    ASSERT_EQ(a.tensors.size(), b.tensors.size());
    for (const auto& [name, tensor] : a.tensors) {
      ASSERT_TRUE(b.tensors.count(name)) << name;
      EXPECT_EQ(tensor.shape, b.tensors.at(name).shape) << name;
      EXPECT_EQ(tensor.bytes, b.tensors.at(name).bytes) << name;
    }
    a.metadata.erase("summary");
    b.metadata.erase("summary");
    EXPECT_EQ(a.metadata, b.metadata);
    for (const std::string& f : {lib, cli, checkpoint}) std::remove(f.c_str());
  }
}
#endif

}  // namespace
}  // namespace innik
