// No file lost, no silent NaN (issue 17): every output path checked before
// work starts, every number parsed strictly, every non-finite result an
// error. Each case runs the real innik; the figures go to
// docs/reliability.md.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_process.hpp"
#include "innik/model/model.hpp"
#include "overflow_models.hpp"

namespace innik {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A run's limit on its address space: memory estimates are then checked
// against it whatever the machine has.
constexpr long kSixteenGb = 16L << 30;

class CliReliability : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string tmpl = (fs::temp_directory_path() / "innik-reliability-XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    good_ = dir_ + "/good.innik";
    fs::copy_file(std::string(INNIK_SOURCE_DIR) + "/models/planar4-expost.innik", good_);
    good_bytes_ = read_bytes(good_);
  }
  static void TearDownTestSuite() {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
    std::printf("[ CLI cases ] %d inputs tried\n", g_cases);
  }
  static std::string path(const std::string& name) { return dir_ + "/" + name; }
  static std::vector<std::string> tiny_train(const std::string& out) {
    return {"train", "--dof",     "4",    "--hidden", "8",     "--blocks",
            "2",     "--samples", "2000", "--epochs", "1",     "--batch",
            "100",   "--threads", "1",    "--quiet",  "--out", out};
  }
  static std::vector<std::string> with(std::vector<std::string> a,
                                       const std::vector<std::string>& extra) {
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  static std::string dir_, good_, good_bytes_;
};
std::string CliReliability::dir_, CliReliability::good_, CliReliability::good_bytes_;

bool is_char_device(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

// Case 1: a device, fifo or directory is never replaced by a regular file.
TEST_F(CliReliability, OutputsThatAreNotRegularFilesAreRefused) {
  const std::string fifo = path("fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  for (const std::string& target : {std::string("/dev/null"), fifo}) {
    expect_rejected({"data", "--samples", "20003", "--out", target}, target);
    expect_rejected(tiny_train(target), target);
    expect_rejected({"refit", "--model", good_, "--density", "gaussian", "--out", target}, target);
    expect_rejected({"plot", "training", "--model", good_, "--out", target}, target);
    expect_rejected(with(tiny_train(path("t1.innik")), {"--checkpoint", target}), target);
  }
  EXPECT_TRUE(is_char_device("/dev/null"));
  struct stat st;
  ASSERT_EQ(::stat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_FALSE(fs::exists(path("t1.innik")));
}

// Case 2: a --data-cache that is not a cache (here a model) is refused and
// left as it was.
TEST_F(CliReliability, DataCacheThatIsNotACacheIsNeverOverwritten) {
  const std::string model = path("cache-is-model.innik");
  fs::copy_file(good_, model);
  expect_rejected(with(tiny_train(path("t2.innik")), {"--data-cache", model}), "not overwritten");
  EXPECT_EQ(read_bytes(model), good_bytes_);
  EXPECT_FALSE(fs::exists(path("t2.innik")));
}

// Case 3: no command writes over one of its inputs.
TEST_F(CliReliability, NoCommandWritesOverItsOwnInput) {
  expect_rejected({"plot", "training", "--model", good_, "--out", good_}, "own input");
  expect_rejected({"plot", "solutions", "--model", good_, "--pose", "1,0.5", "--out", good_},
                  "own input");
  expect_rejected({"plot", "latents", "--model", good_, "--out", good_}, "own input");
  // The same file under another name.
  const std::string link = path("link.innik");
  fs::create_symlink(good_, link);
  expect_rejected({"plot", "training", "--model", link, "--out", good_}, "own input");
  EXPECT_EQ(read_bytes(good_), good_bytes_);
}

// Case 5: model files that overflow the float network, and such poses.
TEST_F(CliReliability, FloatOverflowModelsAndPosesAreRefused) {
  for (const auto& [name, model] : testing_support::float_overflow_models(load_model(good_))) {
    const std::string p = path(name + ".innik");
    save_model(p, model);
    expect_rejected({"solve", "--model", p, "--pose", "1,0.5"}, "overflow the float network");
    expect_rejected({"eval", "--model", p}, "overflow the float network");
  }
  expect_rejected({"solve", "--model", good_, "--pose", "1e39,0"}, "float range");
  expect_rejected({"solve", "--model", good_, "--pose", "0,-4e38"}, "float range");
}

// Case 6: a fresh run never deletes an interrupted run's checkpoint.
TEST_F(CliReliability, ExistingCheckpointIsNeverDeletedByAFreshRun) {
  const std::string out = path("t6.innik"), ckpt = out + ".ckpt";
  const Outcome r = run_innik(with(tiny_train(out), {"--max-seconds", "1e-9"}));
  ASSERT_EQ(r.status, 0) << r.output;
  ASSERT_TRUE(fs::exists(ckpt));
  const std::string saved = read_bytes(ckpt);
  expect_rejected(tiny_train(out), "--resume " + ckpt);
  EXPECT_EQ(read_bytes(ckpt), saved);
  // Case 12: resuming with other settings is refused, naming them.
  expect_rejected(with(tiny_train(out), {"--resume", ckpt, "--lr", "0.002"}), "schedule");
  expect_rejected(with(tiny_train(out), {"--resume", ckpt, "--w-cycle", "2"}), "weights");
  expect_rejected(with(tiny_train(out), {"--resume", ckpt, "--method", "expost-literal"}),
                  "weights");
  EXPECT_EQ(read_bytes(ckpt), saved);
  // The same settings continue.
  const Outcome resumed = run_innik(with(tiny_train(out), {"--resume", ckpt}));
  EXPECT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_TRUE(fs::exists(out));
}

// Case 7: a name too long for its temporary file is refused before work.
TEST_F(CliReliability, NamesThatCannotBeWrittenAreRefusedBeforeTraining) {
  const long name_max = ::pathconf(dir_.c_str(), _PC_NAME_MAX);
  ASSERT_GT(name_max, 20);
  const std::string long_out = path(std::string(static_cast<std::size_t>(name_max) - 4, 'o'));
  expect_rejected(tiny_train(long_out), "too long");
  expect_rejected({"data", "--samples", "20003", "--out", long_out}, "too long");
  // Fits itself, but not its checkpoint OUT.ckpt's temporary name.
  const std::string ckpt_too_long = path(std::string(static_cast<std::size_t>(name_max) - 14, 'c'));
  expect_rejected(tiny_train(ckpt_too_long), "--checkpoint");
  EXPECT_TRUE(fs::is_empty(dir_) || !fs::exists(ckpt_too_long));
}

// Case 8: compare and ablate cap k (their metrics cost k^2 per pose).
TEST_F(CliReliability, CompareAndAblateCapK) {
  expect_rejected({"compare", "--model", good_, "-k", "1001"}, "-k");
  expect_rejected({"ablate", "-k", "1001"}, "-k");
  const Outcome help = run_innik({"compare", "--help"});
  EXPECT_THAT(help.output, HasSubstr("at most 1000"));
}

// Case 9: memory is estimated before allocating.
TEST_F(CliReliability, ImpossibleMemoryIsRefusedNamingTheFigure) {
  const IkModel good = load_model(good_);
  const auto with_dataset = [&](DatasetRecipe d) {
    ModelProvenance provenance = good.provenance();
    provenance.dataset = d;
    return good.with_density(std::shared_ptr<const LatentDensity>(good.density().clone()),
                             provenance);
  };
  const std::string p = path("huge-recipe.innik");
  save_model(p, with_dataset({2147483648, 10000, 10000, 0}));
  expect_rejected({"eval", "--model", p}, "2147483648 samples needs about", kSixteenGb);
  expect_rejected({"eval", "--model", good_, "--samples-per-pose", "100000"}, "GB of memory",
                  kSixteenGb);
  expect_rejected({"data", "--samples", "2147483648"}, "GB of memory", kSixteenGb);
  save_model(p, with_dataset({-5, 1, 1, 0}));
  expect_rejected({"eval", "--model", p}, "recipe");
}

// Case 4: thread starts that fail (here: 1000 threads' stacks do not fit in
// a 2 GB address space) leave their work to the threads that did start;
// the dataset is the one a single thread makes.
TEST_F(CliReliability, FailedThreadStartsLoseNoWork) {
  const std::vector<std::string> args = {"data", "--samples", "200000", "--json"};
  const Outcome one = run_innik(with(args, {"--threads", "1"}));
  ASSERT_EQ(one.status, 0) << one.output;
  const Outcome many = run_innik(with(args, {"--threads", "1000"}), 2L << 30);
  EXPECT_EQ(many.status, 0) << many.output;
  EXPECT_THAT(many.output, Not(HasSubstr("terminate called")));
  const auto summary = [](const std::string& text) {
    nlohmann::json j = nlohmann::json::parse(text);
    j.erase("seconds");
    j.erase("threads");
    return j;
  };
  EXPECT_EQ(summary(many.output), summary(one.output));
}

// Case 10: the default backend converges at exactly full reach.
TEST_F(CliReliability, FullReachConverges) {
  const Outcome r = run_innik({"solve", "--model", good_, "--pose", "2.5,0"});
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("converged 10/10")) << r.output;
}

// Case 11: one strict parser for every number.
TEST_F(CliReliability, NumbersAreParsedStrictlyEverywhere) {
  const std::string too_big = "18446744073709551616";  // 2^64
  const std::vector<std::vector<std::string>> seeded = {
      {"data", "--samples", "20003"},
      {"solve", "--model", good_, "--pose", "1,0.5"},
      {"eval", "--model", good_, "--poses", "5"},
      {"compare", "--model", good_, "--poses", "1"},
      {"refit", "--model", good_, "--density", "gaussian", "--out", path("r.innik")},
      {"plot", "solutions", "--model", good_, "--pose", "1,0.5", "--out", path("p.svg")},
      {"plot", "latents", "--model", good_, "--out", path("p.svg")},
      {"ablate"},
      tiny_train(path("t11.innik"))};
  for (const auto& args : seeded) {
    expect_rejected(with(args, {"--seed", too_big}), "--seed");
    expect_rejected(with(args, {"--seed", "-1"}), "--seed");
    expect_rejected(with(args, {"--seed", "1.5"}), "--seed");
  }
  for (const char* option : {"--w-supervised", "--w-latent", "--w-rec", "--w-logdet", "--w-cycle",
                             "--w-forward", "--w-mmd-latent", "--w-mmd-backward"}) {
    expect_rejected(with(tiny_train(path("t11.innik")), {option, "nan"}), option);
    expect_rejected(with(tiny_train(path("t11.innik")), {option, "-2"}), option);
    expect_rejected(with(tiny_train(path("t11.innik")), {option, "inf"}), option);
  }
  expect_rejected(with(tiny_train(path("t11.innik")), {"--warmup", "-5"}), "--warmup");
  expect_rejected(with(tiny_train(path("t11.innik")), {"--mmd-ramp", "-2"}), "--mmd-ramp");
  expect_rejected(with(tiny_train(path("t11.innik")), {"--lr", "1e999"}), "--lr");
  expect_rejected({"solve", "--model", good_, "--pose", "1,0.5", "--tolerance", "1e-9x"},
                  "--tolerance");
  expect_rejected({"solve", "--model", good_, "--pose", "1,0.5", "-k", "1e1"}, "-k");
  EXPECT_FALSE(fs::exists(path("t11.innik")));
  // The largest seed is a seed.
  const Outcome r = run_innik(
      {"solve", "--model", good_, "--pose", "1,0.5", "-k", "2", "--seed", "18446744073709551615"});
  EXPECT_EQ(r.status, 0) << r.output;
}

// Case 13: one error, one line.
TEST_F(CliReliability, DivergingTrainingIsOneLine) {
  expect_rejected(with(tiny_train(path("t13.innik")), {"--lr", "1e300"}), "training diverged");
  EXPECT_FALSE(fs::exists(path("t13.innik")));
}

// Case 14: reproduce refuses a models directory that does not exist.
TEST_F(CliReliability, ReproduceRefusesAMissingModelsDirectory) {
  expect_rejected({"reproduce", "--models", path("typo-dir")}, "create it");
  EXPECT_FALSE(fs::exists(path("typo-dir")));
}

}  // namespace
}  // namespace innik
