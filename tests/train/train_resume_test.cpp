// train(): checkpoints, stopping and resuming to the same result, and the
// checkpoints a run refuses to resume from.
#include "innik/train/train.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/safetensors.hpp"
#include "innik/core/file_error.hpp"
#include "innik/data/dataset.hpp"
#include "train_fixtures.hpp"

namespace innik {
namespace {

using innik::testing::data;
using innik::testing::expect_same_history;
using innik::testing::kTrainSize;
using innik::testing::robot;
using innik::testing::same_bits;
using innik::testing::TempFile;
using innik::testing::tiny_config;
using innik::testing::tiny_options;
using ::testing::HasSubstr;

TEST(Train, ResumeAfterCallbackStopMatchesStraightRun) {
  const int epochs = 4;
  Inn<float> straight(tiny_config());
  const TrainSummary sa = train(straight, robot(), data(), tiny_options(epochs));
  ASSERT_EQ(sa.termination, TrainTermination::kEpochsDone);

  TempFile ckpt("callback");
  TrainOptions o = tiny_options(epochs);
  o.checkpoint_path = ckpt.path();
  o.on_epoch = [](const EpochReport& r) { return r.epoch != 2; };
  Inn<float> first(tiny_config());
  const TrainSummary s1 = train(first, robot(), data(), o);
  ASSERT_EQ(s1.termination, TrainTermination::kStopped) << s1.brief_report();
  EXPECT_EQ(s1.history.size(), 2u);
  EXPECT_EQ(s1.checkpoint, ckpt.path());
  ASSERT_TRUE(std::filesystem::exists(ckpt.path()));
  // Written atomically: no temporary file is left beside it.
  for (const auto& entry :
       std::filesystem::directory_iterator(std::filesystem::path(ckpt.path()).parent_path())) {
    EXPECT_EQ(entry.path().string().rfind(ckpt.path() + ".tmp.", 0), std::string::npos)
        << entry.path();
  }
  expect_same_history(std::vector<EpochReport>(sa.history.begin(), sa.history.begin() + 2),
                      s1.history);

  // A fresh network (same config) resumes with the same options.
  Inn<float> resumed(tiny_config());
  TrainOptions r = o;
  r.resume_from = ckpt.path();
  const TrainSummary s2 = train(resumed, robot(), data(), r);
  EXPECT_EQ(s2.termination, TrainTermination::kEpochsDone) << s2.brief_report();
  EXPECT_TRUE(same_bits(resumed.params(), straight.params()));
  expect_same_history(s2.history, sa.history);
  EXPECT_EQ(s2.steps, sa.steps);
  EXPECT_EQ(s2.samples_seen, sa.samples_seen);
}

TEST(Train, StopFlagSetBeforeRunStopsAfterFirstBatchAndResumes) {
  const int epochs = 2;
  Inn<float> straight(tiny_config());
  const TrainSummary sa = train(straight, robot(), data(), tiny_options(epochs));

  TempFile ckpt("flag");
  std::atomic<bool> stop{true};
  TrainOptions o = tiny_options(epochs);
  o.checkpoint_path = ckpt.path();
  o.stop = &stop;
  Inn<float> first(tiny_config());
  const Vec<float> initial = first.params();
  const TrainSummary s1 = train(first, robot(), data(), o);
  ASSERT_EQ(s1.termination, TrainTermination::kStopped) << s1.brief_report();
  EXPECT_FALSE(s1.message.empty());
  EXPECT_EQ(s1.steps, 1);
  EXPECT_EQ(s1.samples_seen, 200);
  EXPECT_TRUE(s1.history.empty());
  EXPECT_FALSE(same_bits(first.params(), initial));  // the one step was taken
  EXPECT_EQ(s1.checkpoint, ckpt.path());
  ASSERT_TRUE(std::filesystem::exists(ckpt.path()));

  stop = false;
  Inn<float> resumed(tiny_config());
  TrainOptions r = o;
  r.resume_from = ckpt.path();
  const TrainSummary s2 = train(resumed, robot(), data(), r);
  EXPECT_EQ(s2.termination, TrainTermination::kEpochsDone) << s2.brief_report();
  EXPECT_TRUE(same_bits(resumed.params(), straight.params()));
  // The interrupted epoch's mean loss includes the batch of the first session.
  expect_same_history(s2.history, sa.history);
  EXPECT_EQ(s2.steps, sa.steps);
  EXPECT_EQ(s2.samples_seen, sa.samples_seen);
}

TEST(Train, StopFlagSetFromCallbackStopsMidEpochAndResumes) {
  const int epochs = 3;
  Inn<float> straight(tiny_config());
  const TrainSummary sa = train(straight, robot(), data(), tiny_options(epochs));

  TempFile ckpt("flag_cb");
  std::atomic<bool> stop{false};
  TrainOptions o = tiny_options(epochs);
  o.checkpoint_path = ckpt.path();
  o.stop = &stop;
  o.on_epoch = [&](const EpochReport& r) {
    if (r.epoch == 1) stop = true;  // the run stops after epoch 2's first batch
    return true;
  };
  Inn<float> first(tiny_config());
  const TrainSummary s1 = train(first, robot(), data(), o);
  ASSERT_EQ(s1.termination, TrainTermination::kStopped) << s1.brief_report();
  EXPECT_EQ(s1.steps, kTrainSize / 200 + 1);
  EXPECT_EQ(s1.history.size(), 1u);

  stop = false;
  Inn<float> resumed(tiny_config());
  TrainOptions r = o;
  r.on_epoch = nullptr;
  r.resume_from = ckpt.path();
  const TrainSummary s2 = train(resumed, robot(), data(), r);
  EXPECT_EQ(s2.termination, TrainTermination::kEpochsDone) << s2.brief_report();
  EXPECT_TRUE(same_bits(resumed.params(), straight.params()));
  expect_same_history(s2.history, sa.history);
  EXPECT_EQ(s2.samples_seen, sa.samples_seen);
}

TEST(Train, FinishedRunWritesAFinalCheckpoint) {
  TempFile ckpt("final");
  TrainOptions o = tiny_options(1);
  o.checkpoint_path = ckpt.path();
  Inn<float> inn(tiny_config());
  const TrainSummary s = train(inn, robot(), data(), o);
  EXPECT_EQ(s.termination, TrainTermination::kEpochsDone);
  EXPECT_EQ(s.checkpoint, ckpt.path());
  ASSERT_TRUE(std::filesystem::exists(ckpt.path()));
  // Resuming a finished run trains no further and keeps its result.
  Inn<float> resumed(tiny_config());
  TrainOptions r = tiny_options(1);
  r.resume_from = ckpt.path();
  const TrainSummary s2 = train(resumed, robot(), data(), r);
  EXPECT_EQ(s2.termination, TrainTermination::kEpochsDone);
  EXPECT_TRUE(same_bits(resumed.params(), inn.params()));
  EXPECT_EQ(s2.steps, s.steps);
  expect_same_history(s2.history, s.history);
}

TEST(Train, ResumeRefusesAnotherNetworkOrDataset) {
  TempFile ckpt("context");
  TrainOptions o = tiny_options(1);
  o.checkpoint_path = ckpt.path();
  Inn<float> inn(tiny_config());
  train(inn, robot(), data(), o);
  TrainOptions r = tiny_options(1);
  r.resume_from = ckpt.path();
  // Same parameter count, another function: a different soft clamp.
  InnConfig other_clamp = tiny_config();
  other_clamp.clamp = 1.0;
  Inn<float> a(other_clamp);
  const Vec<float> before = a.params();
  try {
    train(a, robot(), data(), r);
    ADD_FAILURE() << "resumed a checkpoint of another network";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("resume"));
  }
  EXPECT_TRUE(same_bits(a.params(), before));  // left as it was
  // The same network on another dataset (another seed).
  DatasetOptions d;
  d.samples = 20000;
  d.validation = 2000;
  d.test = 2000;
  d.seed = 12;
  const DataSplits other_data = generate_dataset(robot(), JointPrior::paper(4), d);
  Inn<float> b(tiny_config());
  EXPECT_THROW(train(b, robot(), other_data, r), std::invalid_argument);
}

// A resumed run with another learning rate, loss weight or method would
// record the new settings as if they held for the whole run: refused,
// naming the setting (issue 17, case 12).
TEST(Train, ResumeRefusesOtherTrainingSettings) {
  TempFile ckpt("settings");
  TrainOptions o = tiny_options(1);
  o.checkpoint_path = ckpt.path();
  Inn<float> inn(tiny_config());
  train(inn, robot(), data(), o);
  auto refused = [&](const char* setting, auto change) {
    TrainOptions r = tiny_options(1);
    r.resume_from = ckpt.path();
    change(r);
    Inn<float> again(tiny_config());
    try {
      train(again, robot(), data(), r);
      ADD_FAILURE() << "resumed with another " << setting;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr(setting));
    }
  };
  refused("schedule", [](TrainOptions& r) { r.schedule.lr *= 2; });
  refused("weights", [](TrainOptions& r) { r.weights.cycle += 1; });
  refused("method", [](TrainOptions& r) { r.method = TrainMethod::kBidirectional; });
  refused("adam", [](TrainOptions& r) { r.adam.clip_norm = 1; });
  // The same settings resume.
  TrainOptions r = tiny_options(1);
  r.resume_from = ckpt.path();
  Inn<float> same(tiny_config());
  EXPECT_EQ(train(same, robot(), data(), r).termination, TrainTermination::kEpochsDone);
}

TEST(Train, ResumeFromMissingOrBadCheckpointThrowsFileError) {
  TempFile missing("missing");
  TempFile garbage("garbage");
  TempFile foreign("foreign");
  TempFile other_size("other_size");
  TempFile bad_meta("bad_meta");
  {
    std::ofstream out(garbage.path(), std::ios::binary);
    out << "this is not a safetensors file, just some text of a reasonable size";
  }
  {  // A valid safetensors file that is no checkpoint.
    detail::TensorFile f;
    const float x[3] = {1, 2, 3};
    f.tensors["params"] = detail::make_tensor(x, {3});
    f.metadata["format"] = "something-else";
    detail::save_safetensors(foreign.path(), f);
  }
  {  // A checkpoint of a network with another size.
    InnConfig c = tiny_config();
    c.hidden = 16;
    Inn<float> small(c);
    TrainOptions o = tiny_options(1);
    o.checkpoint_path = other_size.path();
    train(small, robot(), data(), o);
  }
  {  // A real checkpoint whose history metadata is corrupt.
    Inn<float> inn(tiny_config());
    TrainOptions o = tiny_options(1);
    o.checkpoint_path = bad_meta.path();
    train(inn, robot(), data(), o);
    detail::TensorFile f = detail::load_safetensors(bad_meta.path());
    f.metadata["history"] = "[{\"epoch\": ";
    detail::save_safetensors(bad_meta.path(), f);
  }
  for (const TempFile* file : {&missing, &garbage, &foreign, &other_size, &bad_meta}) {
    Inn<float> inn(tiny_config());
    TrainOptions o = tiny_options(1);
    o.resume_from = file->path();
    try {
      train(inn, robot(), data(), o);
      ADD_FAILURE() << "no exception resuming from " << file->path();
    } catch (const FileError& e) {
      EXPECT_EQ(e.path(), file->path());
      EXPECT_THAT(e.what(), HasSubstr(file->path()));
      EXPECT_FALSE(e.problem().empty());
    }
  }
}

}  // namespace
}  // namespace innik
