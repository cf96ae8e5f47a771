// The innik command line under bad input: every subcommand is run as a real
// process with broken files, malformed numbers, out-of-range counts, unknown
// and contradictory options. Each must exit with status 2 and print one line
// that names the problem, never a stack trace or std::terminate's message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "cli_process.hpp"
#include "innik/solve/solver.hpp"

namespace innik {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// One temporary directory with a good model and its broken variants.
class CliBadInput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string tmpl = (fs::temp_directory_path() / "innik-cli-test-XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    good_ = dir_ + "/good.innik";
    const std::string bytes =
        read_bytes(std::string(INNIK_SOURCE_DIR) + "/models/planar4-expost.innik");
    ASSERT_GT(bytes.size(), 1000u);
    write_bytes(good_, bytes);
    write_bytes(dir_ + "/truncated.innik", bytes.substr(0, bytes.size() / 2));
    std::string flipped = bytes;
    flipped[1] ^= 0x08;  // header length + 2048: the JSON header ends elsewhere
    write_bytes(dir_ + "/flipped.innik", flipped);
    std::string flipped_data = bytes;
    // The last byte holds the sign of prior.upper's last limit (tensors are
    // stored in name order): +inf becomes -inf, below the lower limit.
    flipped_data[flipped_data.size() - 1] ^= static_cast<char>(0x80);
    write_bytes(dir_ + "/flipped-data.innik", flipped_data);
    write_bytes(dir_ + "/empty.innik", "");
    write_bytes(dir_ + "/garbage.innik", std::string(4096, '\x5a'));
    fs::create_directory(dir_ + "/directory.innik");
  }
  static void TearDownTestSuite() {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
    std::printf("[ CLI cases ] %d bad inputs tried\n", g_cases);
  }
  static std::string path(const std::string& name) { return dir_ + "/" + name; }

  static std::string dir_, good_;
};
std::string CliBadInput::dir_, CliBadInput::good_;

TEST_F(CliBadInput, GoodModelSolves) {
  const Outcome r = run_innik({"solve", "--model", good_, "--pose", "1,0.5", "-k", "3"});
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("converged"));
}

TEST_F(CliBadInput, SolveRefusesBrokenModelFiles) {
  const std::vector<std::string> pose = {"--pose", "1,0.5"};
  auto solve = [&](const std::string& model) {
    std::vector<std::string> args = {"solve", "--model", model};
    args.insert(args.end(), pose.begin(), pose.end());
    return args;
  };
  expect_rejected(solve(path("truncated.innik")), "truncated");
  expect_rejected(solve(path("flipped.innik")), "flipped.innik");
  expect_rejected(solve(path("flipped-data.innik")), "prior");
  expect_rejected(solve(path("empty.innik")), "empty.innik");
  expect_rejected(solve(path("garbage.innik")), "header length");
  expect_rejected(solve(path("missing.innik")), "missing.innik");
  expect_rejected(solve(path("directory.innik")), "directory");
}

TEST_F(CliBadInput, SolveRefusesBadPoses) {
  auto solve = [&](const std::string& pose) {
    return std::vector<std::string>{"solve", "--model", good_, "--pose", pose};
  };
  expect_rejected(solve("1"), "--pose");
  expect_rejected(solve("1,2,3"), "--pose");
  expect_rejected(solve("inf,0"), "finite");
  expect_rejected(solve("0,-inf"), "finite");
  expect_rejected(solve("nan,0"), "finite");
  expect_rejected(solve("1e999,0"), "--pose");
  expect_rejected(solve("a,b"), "not a number");
  expect_rejected(solve("1,"), "--pose");
  expect_rejected(solve(",1"), "--pose");
  expect_rejected(solve("1,,2"), "--pose");
  expect_rejected(solve("0x,1"), "not a number");
  expect_rejected(solve(""), "--pose");
}

TEST_F(CliBadInput, SolveRefusesBadCountsAndOptions) {
  auto solve = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"solve", "--model", good_, "--pose", "1,0.5"};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  expect_rejected(solve({"-k", "0"}), "-k");
  expect_rejected(solve({"-k", "-3"}), "-k");
  expect_rejected(solve({"-k", std::to_string(kMaxSolutions + 1)}), "-k");
  expect_rejected(solve({"-k", "99999999999999999999"}), "-k");
  expect_rejected(solve({"-k", "ten"}), "-k");
  expect_rejected(solve({"--tolerance", "-1"}), "tolerance");
  expect_rejected(solve({"--tolerance", "nan"}), "tolerance");
  expect_rejected(solve({"--seed-pull", "-1"}), "seed_pull");
  expect_rejected(solve({"--backend", "magic"}), "magic");
  expect_rejected(solve({"--bogus"}), "--bogus");
  expect_rejected(solve({"--no-refine", "--backend", "ceres"}), "--no-refine");
  expect_rejected({"solve", "--pose", "1,0"}, "--model");
  expect_rejected({"solve", "--model", good_}, "--pose");
}

TEST_F(CliBadInput, TopLevel) {
  expect_rejected({}, "subcommand");
  expect_rejected({"fly"}, "'fly' is not an innik command");
  expect_rejected({"--bogus"}, "'--bogus' is not an innik command");
  expect_rejected({"--bogus", "solve"}, "--bogus");
}

TEST_F(CliBadInput, Data) {
  expect_rejected({"data", "--dof", "1"}, "--dof");
  expect_rejected({"data", "--dof", "1000"}, "--dof");
  expect_rejected({"data", "--samples", "10"}, "--samples");
  expect_rejected({"data", "--samples", "-5"}, "--samples");
  expect_rejected({"data", "--threads", "-1"}, "--threads");
  expect_rejected({"data", "--seed", "-1"}, "--seed");
  expect_rejected({"data", "--samples", "20003", "--out", path("directory.innik")},
                  "directory.innik");
  expect_rejected({"data", "--samples", "20003", "--out", path("no/such/dir/cache.bin")},
                  "cache.bin");
  expect_rejected({"data", "--extra"}, "--extra");
}

TEST_F(CliBadInput, DataRefusesBadUrdfs) {
  const std::string panda = std::string(INNIK_SOURCE_DIR) + "/robots/panda.urdf";
  const std::string chain = R"(<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
    <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
      <axis xyz="AXIS"/><limit lower="LOWER" upper="1" effort="0" velocity="0"/></joint>
    <joint name="j2" type="JTYPE"><parent link="b"/><child link="c"/>
      <limit lower="-1" upper="1" effort="0" velocity="0"/></joint></robot>)";
  auto variant = [&](const std::string& name, const std::string& axis, const std::string& lower,
                     const std::string& type) {
    std::string xml = chain;
    xml.replace(xml.find("AXIS"), 4, axis);
    xml.replace(xml.find("LOWER"), 5, lower);
    xml.replace(xml.find("JTYPE"), 5, type);
    write_bytes(path(name), xml);
    return path(name);
  };
  expect_rejected({"data", "--robot", path("none.urdf")}, "none.urdf: cannot open: No such file");
  expect_rejected({"data", "--robot", path("directory.innik")}, "directory.innik");
  write_bytes(path("broken.urdf"), "<robot name='x'><link name='a'>");
  expect_rejected({"data", "--robot", path("broken.urdf")}, "broken.urdf: not a valid URDF");
  expect_rejected({"data", "--robot", variant("zero.urdf", "0 0 0", "-1", "revolute")},
                  "zero.urdf: joint 'j1': <axis> is zero");
  expect_rejected({"data", "--robot", variant("swapped.urdf", "0 0 1", "2", "revolute")},
                  "swapped.urdf: joint 'j1': <limit> lower 2 is above upper 1");
  expect_rejected({"data", "--robot", variant("floating.urdf", "0 0 1", "-1", "floating")},
                  "floating.urdf: joint 'j2': floating");
  expect_rejected({"data", "--robot", panda, "--tip", "nowhere"}, "link 'nowhere' (tip)");
  expect_rejected({"data", "--robot", panda, "--base", "panda_link8"}, "no movable joint");
  expect_rejected({"data", "--robot", panda, "--dof", "4"}, "--dof");
  expect_rejected({"data", "--tip", "panda_link7"}, "need --robot");
  expect_rejected({"data", "--prior", "uniform"}, "needs --robot");
  expect_rejected({"data", "--robot", panda, "--prior", "beta"}, "--prior");
}

TEST_F(CliBadInput, Eval) {
  expect_rejected({"eval", "--model", path("truncated.innik")}, "truncated");
  expect_rejected({"eval", "--model", path("missing.innik")}, "missing.innik");
  expect_rejected({"eval", "--model", good_, "--samples-per-pose", "0"}, "--samples-per-pose");
  expect_rejected({"eval", "--model", good_, "--poses", "-1"}, "--poses");
  expect_rejected({"eval", "--model", good_, "--refit-density", "lumpy"}, "lumpy");
  expect_rejected({"eval"}, "--model");
}

TEST_F(CliBadInput, Compare) {
  expect_rejected({"compare", "--model", path("garbage.innik")}, "garbage.innik");
  expect_rejected({"compare", "--model", good_, "-k", "0"}, "-k");
  expect_rejected({"compare", "--model", good_, "-k", "100001"}, "-k");
  expect_rejected({"compare", "--model", good_, "--poses", "0"}, "--poses");
  expect_rejected({"compare", "--model", good_, "--poses", "100000000"}, "--poses");
  expect_rejected({"compare", "--model", good_, "--radius", "-1"}, "--radius");
  expect_rejected({"compare", "--model", good_, "--json", "--csv"}, "--json");
}

TEST_F(CliBadInput, Reproduce) {
  // A models directory holding a corrupt model: refused, not retrained.
  const std::string models = path("models");
  fs::create_directory(models);
  write_bytes(models + "/planar4-bidirectional.innik", "not a model");
  expect_rejected({"reproduce", "--models", models}, "planar4-bidirectional.innik");
  expect_rejected({"reproduce", "--models", good_}, "--models");
  expect_rejected({"reproduce", "--quick", "--models", models}, "--quick");
  expect_rejected({"reproduce", "--unknown"}, "--unknown");
}

// Tiny training runs (well under a second each).
std::vector<std::string> tiny_train(int dof, const std::string& out, int hidden = 8) {
  return {"train",
          "--dof",
          std::to_string(dof),
          "--hidden",
          std::to_string(hidden),
          "--blocks",
          "2",
          "--samples",
          "2000",
          "--epochs",
          "1",
          "--batch",
          "100",
          "--threads",
          "1",
          "--quiet",
          "--out",
          out};
}

std::vector<std::string> with(std::vector<std::string> args,
                              const std::vector<std::string>& extra) {
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

TEST_F(CliBadInput, Train) {
  const std::string out = path("t.innik");
  expect_rejected(with(tiny_train(4, out), {"--method", "magic"}), "--method");
  expect_rejected(with(tiny_train(4, out), {"--optimizer", "sgd"}), "--optimizer");
  expect_rejected(with(tiny_train(4, out), {"--optimizer", "nlopt:nope"}), "nope");
  expect_rejected(with(tiny_train(4, out), {"--density", "lumpy"}), "lumpy");
  expect_rejected(with(tiny_train(4, out), {"--schedule", "wavy"}), "wavy");
  expect_rejected(with(tiny_train(4, out), {"--lr", "nan"}), "lr");
  expect_rejected(with(tiny_train(4, out), {"--lr", "-1"}), "lr");
  expect_rejected(with(tiny_train(4, out), {"--clamp", "inf"}), "clamp");
  expect_rejected(with(tiny_train(4, out), {"--epochs", "0"}), "--epochs");
  expect_rejected(with(tiny_train(4, out), {"--batch", "0"}), "--batch");
  expect_rejected(with(tiny_train(4, out), {"--threads", "0"}), "--threads");
  expect_rejected(with(tiny_train(4, out), {"--max-seconds", "-1"}), "--max-seconds");
  expect_rejected(with(tiny_train(4, out), {"--checkpoint", out}), "--checkpoint");
  expect_rejected(with(tiny_train(4, out), {"--resume", path("missing.ckpt")}), "--resume");
  expect_rejected(with(tiny_train(4, out), {"--resume", path("garbage.innik")}), "garbage.innik");
  // A model file is not a checkpoint.
  expect_rejected(with(tiny_train(4, out), {"--resume", good_}), "good.innik");
  expect_rejected(tiny_train(4, path("no/such/dir/t.innik")), "t.innik");
  expect_rejected(tiny_train(4, path("directory.innik")), "directory.innik");
  expect_rejected({"train", "--dof", "4"}, "--out");
}

// A checkpoint of a 4-DOF run handed to a 5-DOF run: refused, naming the
// mismatch, and nothing written.
TEST_F(CliBadInput, TrainResumeOfAnotherRobot) {
  const std::string out4 = path("r4.innik"), ckpt = path("r4.innik.ckpt");
  // A time budget ends the run at once and keeps its checkpoint.
  const Outcome r = run_innik(with(tiny_train(4, out4), {"--max-seconds", "1e-9"}));
  ASSERT_EQ(r.status, 0) << r.output;
  ASSERT_TRUE(fs::exists(ckpt));
  const std::string out5 = path("r5.innik");
  expect_rejected(with(tiny_train(5, out5), {"--resume", ckpt}), "r4.innik.ckpt");
  EXPECT_FALSE(fs::exists(out5));
  expect_rejected(with(tiny_train(4, out5, 9), {"--resume", ckpt}), "r4.innik.ckpt");
  EXPECT_FALSE(fs::exists(out5));
}

// Training that blows up (a learning rate of 10^4) stops with status 2 and
// says why; no model is written from non-finite weights.
TEST_F(CliBadInput, DivergingTrainingStopsWithAMessage) {
  const std::string out = path("diverged.innik");
  const Outcome r = run_innik(with(tiny_train(4, out), {"--lr", "1e4"}));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("training diverged"));
  EXPECT_THAT(r.output, HasSubstr("non-finite"));
  EXPECT_THAT(r.output, Not(HasSubstr("terminate called")));
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(CliBadInput, UnreadableModel) {
  const std::string p = path("unreadable.innik");
  write_bytes(p, read_bytes(good_));
  ::chmod(p.c_str(), 0);
  // Root reads files whatever their mode (CI runs as root): the CLI then
  // runs as the unprivileged "nobody" (65534), from a copy in the test
  // directory (the build tree may be out of its reach), entering the
  // directory but unable to read the file.
  if (::geteuid() != 0) {
    expect_rejected({"solve", "--model", p, "--pose", "1,0"}, "unreadable.innik");
    return;
  }
  const std::string program = path("innik-copy");
  fs::copy_file(INNIK_CLI_PATH, program, fs::copy_options::overwrite_existing);
  ::chmod(program.c_str(), 0755);
  ::chmod(dir_.c_str(), 0711);
  expect_rejected({"solve", "--model", p, "--pose", "1,0"}, "unreadable.innik", 0, 65534, program);
}

}  // namespace
}  // namespace innik
