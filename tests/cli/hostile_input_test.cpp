// Spatial inputs as hostile as the planar ones (issue 26): every --robot
// command against a URDF that nests too deep, files that are not regular
// (FIFOs, devices, directories), times and temperatures without a bound,
// outputs that reach an input by another name, targets and origins whose
// arithmetic overflows, and user text with newlines. Each case runs the real
// innik; the counts go to docs/reliability.md.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "cli_process.hpp"

namespace innik {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

const std::string kPanda = std::string(INNIK_SOURCE_DIR) + "/robots/panda.urdf";
const std::string kPandaModel = std::string(INNIK_SOURCE_DIR) + "/models/panda-conditional.innik";
const std::string kPlanarModel = std::string(INNIK_SOURCE_DIR) + "/models/planar4-expost-w32.innik";
const std::string kPandaPose = "0.4,0.2,0.5,0,1,0,0";

class HostileInput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string tmpl = (fs::temp_directory_path() / "innik-hostile-XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    std::ofstream deep(path("deep.urdf"));
    deep << "<?xml version=\"1.0\"?><robot name=\"r\"><link name=\"a\"/>";
    for (int i = 0; i < 40000; ++i) deep << "<x>";
    for (int i = 0; i < 40000; ++i) deep << "</x>";
    deep << "</robot>";
    ASSERT_EQ(::mkfifo(path("fifo").c_str(), 0644), 0);
  }
  static void TearDownTestSuite() {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
    std::printf("[ CLI cases ] %d inputs tried\n", g_cases);
  }
  static std::string path(const std::string& name) { return dir_ + "/" + name; }
  // Every command that takes --robot, with `urdf` as its robot.
  static std::vector<std::vector<std::string>> robot_commands(const std::string& urdf) {
    return {{"solve", "--robot", urdf, "--pose", kPandaPose},
            {"compare", "--robot", urdf, "--poses", "2"},
            {"bench-ik", "--robot", urdf, "--targets", "2"},
            {"data", "--robot", urdf, "--samples", "20003"},
            {"train", "--robot", urdf, "--method", "conditional", "--out", path("t.innik")},
            {"eval", "--model", kPandaModel, "--robot", urdf},
            {"plot", "solutions", "--robot", urdf, "--pose", kPandaPose, "--out", path("s.svg")}};
  }
  static std::string dir_;
};
std::string HostileInput::dir_;

// Class 1: parsing is bounded. 40 000 levels segfaulted every command.
TEST_F(HostileInput, DeepUrdfIsRefusedByEveryRobotCommand) {
  for (const auto& args : robot_commands(path("deep.urdf"))) {
    expect_rejected(args, "elements nest more than 100 levels deep");
  }
}

// Class 2: what a file is, checked before it is read, the same way for all.
TEST_F(HostileInput, FifosDevicesAndDirectoriesAreRefusedUnread) {
  const std::vector<std::pair<std::string, std::string>> files = {
      {path("fifo"), "is a fifo, not a regular file"},
      {"/dev/zero", "is a character device, not a regular file"},
      {dir_, "is a directory, not a regular file"}};
  for (const auto& [file, why] : files) {
    for (const auto& args : robot_commands(file)) expect_rejected(args, file + ": " + why);
    expect_rejected({"solve", "--model", file, "--pose", "1.5,0.8"}, file + ": " + why);
    expect_rejected({"eval", "--model", file}, file + ": " + why);
    expect_rejected({"plot", "training", "--model", file, "--out", path("t.svg")},
                    file + ": " + why);
  }
}

// Times and temperatures have an upper bound in every command that takes
// them: 1e300 ms on an unreachable target never returned.
TEST_F(HostileInput, TimesAndTemperaturesBeyondTheirRangeAreRefused) {
  expect_rejected({"solve", "--robot", kPanda, "--pose", "10,0,0,1,0,0,0", "--time-cap-ms",
                   "1e300"},
                  "--time-cap-ms: '1e300' is not > 0 and <= 3.6e+06");
  expect_rejected({"compare", "--robot", kPanda, "--time-cap-ms", "3600001"}, "--time-cap-ms");
  expect_rejected({"bench-ik", "--robot", kPanda, "--solvers", "kdl-nr-jl", "--timeout-ms",
                   "1e300"},
                  "--timeout-ms: '1e300' is not > 0 and <= 3.6e+06");
  expect_rejected({"train", "--dof", "4", "--out", path("m.innik"), "--max-seconds", "1e300"},
                  "--max-seconds");
  expect_rejected({"train", "--dof", "4", "--out", path("m.innik"), "--checkpoint-minutes",
                   "1e300"},
                  "--checkpoint-minutes");
  for (const std::string command : {"eval", "solve", "compare"}) {
    std::vector<std::string> args = {command, "--model", kPandaModel, "--temperature", "1e300"};
    if (command == "solve") args.insert(args.end(), {"--pose", kPandaPose});
    if (command == "eval" || command == "solve") args.insert(args.end(), {"--robot", kPanda});
    expect_rejected(args, "--temperature: '1e300' is not > 0 and <= 100");
  }
}

// Class 3: no command writes over its input, by any name that reaches it.
TEST_F(HostileInput, NoCommandWritesOverItsRobotOrModel) {
  const std::string urdf = path("p.urdf");
  fs::copy_file(kPanda, urdf, fs::copy_options::overwrite_existing);
  const std::string bytes = read_bytes(urdf);
  fs::create_hard_link(urdf, path("hard.urdf"));
  fs::create_symlink(urdf, path("soft.urdf"));
  const std::string dot = dir_ + "/./p.urdf";
  for (const std::string& out : {urdf, dot, path("hard.urdf"), path("soft.urdf")}) {
    expect_rejected({"data", "--robot", urdf, "--samples", "20003", "--out", out},
                    "is also --robot");
    expect_rejected({"train", "--robot", urdf, "--method", "conditional", "--out", out},
                    "is also --robot");
    expect_rejected({"plot", "solutions", "--robot", urdf, "--pose", kPandaPose, "--out", out},
                    "is also --robot");
  }
  EXPECT_EQ(read_bytes(urdf), bytes);
  const std::string model = path("m.innik");
  fs::copy_file(kPlanarModel, model, fs::copy_options::overwrite_existing);
  fs::create_symlink(model, path("m-link.innik"));
  expect_rejected({"plot", "solutions", "--model", model, "--pose", "1.5,0.8", "--out",
                   path("m-link.innik")},
                  "is also --model");
  expect_rejected({"train", "--dof", "4", "--resume", model, "--out", path("m-link.innik")},
                  "is also --resume");
  EXPECT_EQ(read_bytes(model), read_bytes(kPlanarModel));
}

// Class 4: no non-finite intermediate is printed as null, nan or a result.
TEST_F(HostileInput, OverflowingTargetsAndOriginsAreErrors) {
  for (const std::string& pose : {std::string("1e154,1e154,0,1,0,0,0"), std::string("0,0,-2e6")}) {
    expect_rejected({"solve", "--robot", kPanda, "--pose", pose, "--json"},
                    "is beyond +-1e+06 m");
  }
  std::string text = read_bytes(kPanda);
  const std::string origin = "xyz=\"0 0 0.333\"";
  ASSERT_NE(text.find(origin), std::string::npos);
  text.replace(text.find(origin), origin.size(), "xyz=\"0 0 1e200\"");
  std::ofstream(path("far.urdf")) << text;
  for (const auto& args : robot_commands(path("far.urdf"))) {
    expect_rejected(args, "<origin> must be finite with xyz within +-10000 m");
  }
}

// Class 5: one error, one line, whatever the user text holds.
TEST_F(HostileInput, UserTextWithNewlinesGivesOneLine) {
  expect_rejected({"solve", "--robot", kPanda, "--tip", "a\nb", "--pose", kPandaPose},
                  "link 'a\\nb' (tip): no such link");
  expect_rejected({"solve", "--robot", kPanda, "--pose", kPandaPose + "\n"}, "--pose");
  expect_rejected({"solve", "--robot", path("no\nsuch\xff.urdf"), "--pose", kPandaPose},
                  "no\\nsuch\\xFF.urdf: cannot open");
  expect_rejected({"fly\nhigh"}, "'fly\\nhigh' is not an innik command");
}

}  // namespace
}  // namespace innik
