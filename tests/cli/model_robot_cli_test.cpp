// A model file carries its robot, through the command line: solve, eval and
// compare take a spatial model without --robot, refuse a --robot that is
// not the model's in one line naming --robot, and a file written before
// (without its URDF) asks for --robot until innik embed-robot rewrites it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_process.hpp"
#include "core/atomic_file.hpp"
#include "core/safetensors.hpp"
#include "innik/core/input_file.hpp"

namespace innik {
namespace {

using ::testing::HasSubstr;

const std::string kPanda = std::string(INNIK_SOURCE_DIR) + "/robots/panda.urdf";
// The smallest committed spatial model (0.9 MB): Panda's position.
const std::string kModel =
    std::string(INNIK_SOURCE_DIR) + "/models/panda-position-conditional.innik";

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "/" + name + std::to_string(::getpid()) + ".innik";
}

// The solutions of `solve --json`, without their times.
nlohmann::json solutions(const std::vector<std::string>& args) {
  const Outcome r = run_innik(args);
  EXPECT_EQ(r.status, 0) << r.output;
  nlohmann::json rows = nlohmann::json::parse(r.output).at("solutions");
  for (nlohmann::json& row : rows) row.erase("seconds");
  return rows;
}

TEST(ModelRobotCli, SolveTakesASpatialModelWithoutItsUrdf) {
  const std::vector<std::string> solve = {"solve",       "--model", kModel, "--pose",
                                          "0.4,0.2,0.5", "-k",      "4",    "--json"};
  const nlohmann::json alone = solutions(solve);
  std::vector<std::string> with_robot = solve;
  for (const char* a : {"--robot", kPanda.c_str(), "--position-only"}) with_robot.push_back(a);
  ASSERT_EQ(alone.size(), 4u);
  EXPECT_EQ(alone, solutions(with_robot));
  // The spatial defaults hold: bounded refinement to 1e-6 m within limits.
  for (const nlohmann::json& row : alone) {
    EXPECT_TRUE(row.at("converged").get<bool>()) << row;
    EXPECT_LT(row.at("position_error").get<double>(), 1e-6);
    EXPECT_TRUE(row.at("within_limits").get<bool>());
  }
}

TEST(ModelRobotCli, EvalAndCompareTakeASpatialModelWithoutItsUrdf) {
  const Outcome eval = run_innik({"eval", "--model", kModel, "--poses", "5", "--samples-per-pose",
                                  "2", "--mmd-poses", "0", "--json"});
  ASSERT_EQ(eval.status, 0) << eval.output;
  const nlohmann::json j = nlohmann::json::parse(eval.output);
  EXPECT_EQ(j.at("robot"), "urdf[cf97b2f150ac20a1,panda_link0,panda_link8]:position");
  EXPECT_EQ(j.at("test_poses"), 5);
  EXPECT_GT(j.at("unrefined_position_mm").at("mean").get<double>(), 0.0);
  const Outcome compare = run_innik({"compare", "--model", kModel, "--solvers", "bounded-lm",
                                     "--poses", "3", "-k", "2", "--json"});
  ASSERT_EQ(compare.status, 0) << compare.output;
  const nlohmann::json rows = nlohmann::json::parse(compare.output);
  ASSERT_EQ(rows.size(), 2u);  // bounded-lm and the model's seeds before it
  EXPECT_EQ(rows[1].at("solver"), "model:conditional");
  EXPECT_GT(rows[1].at("success").get<double>(), 0.0);
}

TEST(ModelRobotCli, AnotherRobotIsRefusedNamingRobot) {
  const std::string iiwa = std::string(INNIK_SOURCE_DIR) + "/robots/iiwa7.urdf";
  const std::vector<std::string> pose = {"--pose", "0.4,0.2,0.5"};
  expect_rejected({"solve", "--model", kModel, "--robot", kPanda, "--pose", "0.4,0.2,0.5,1,0,0,0"},
                  "--robot");  // the full pose: another task
  expect_rejected(
      {"solve", "--model", kModel, "--robot", iiwa, "--position-only", "--pose", "0.4,0.2,0.5"},
      "--robot: " + iiwa);
  expect_rejected({"eval", "--model", kModel, "--robot", kPanda},
                  "another URDF file, chain or task");
  expect_rejected(
      {"compare", "--model", kModel, "--robot", kPanda, "--tip", "panda_link7", "--position-only"},
      "--robot");
  expect_rejected({"solve", "--model", kModel, "--position-only", "--pose", "0.4,0.2,0.5"},
                  "need --robot");
}

TEST(ModelRobotCli, AnOldFileNeedsRobotUntilEmbedRobotRewritesIt) {
  // The committed model less its URDF, as files were written before.
  detail::TensorFile file = detail::load_safetensors(kModel);
  ASSERT_EQ(file.metadata.erase("urdf") + file.metadata.erase("urdf_options"), 2u);
  const std::string old = temp_path("old"), rewritten = temp_path("rewritten");
  detail::save_safetensors(old, file);
  const std::vector<std::string> solve = {"solve",       "--model", old, "--pose",
                                          "0.4,0.2,0.5", "-k",      "2", "--json"};
  expect_rejected(solve, "does not hold its URDF");
  expect_rejected(solve, "--robot FILE");
  std::vector<std::string> with_robot = solve;
  for (const char* a : {"--robot", kPanda.c_str(), "--position-only"}) with_robot.push_back(a);
  const nlohmann::json want = solutions(with_robot);

  expect_rejected({"embed-robot", "--model", old, "--robot", kPanda, "--out", rewritten},
                  "--robot");  // the full pose: not the model's robot
  EXPECT_NE(::access(rewritten.c_str(), F_OK), 0) << "nothing is written when refused";
  const Outcome r = run_innik(
      {"embed-robot", "--model", old, "--robot", kPanda, "--position-only", "--out", rewritten});
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("with its URDF (2985 bytes)"));
  std::vector<std::string> alone = solve;
  alone[2] = rewritten;
  EXPECT_EQ(solutions(alone), want);
  // Only the two keys were added: the tensors are the same bytes.
  const detail::TensorFile back = detail::load_safetensors(rewritten);
  EXPECT_EQ(back.metadata.at("urdf"), read_input_file(kPanda, kMaxUrdfBytes, "a URDF file"));
  ASSERT_EQ(back.tensors.size(), file.tensors.size());
  for (const auto& [name, tensor] : file.tensors) {
    EXPECT_EQ(back.tensors.at(name).bytes, tensor.bytes) << name;
  }
  std::remove(old.c_str());
  std::remove(rewritten.c_str());
}

}  // namespace
}  // namespace innik
