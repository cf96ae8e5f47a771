// The model-free spatial commands as real processes: bench-ik's JSON shape,
// solve --robot's per-solution errors, and bad input (exit 2, one line).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace innik {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

struct Outcome {
  int status = -1;
  std::string out, err;
};

std::string read_all(int fd) {
  std::string s;
  char buf[4096];
  ssize_t n;
  while ((n = ::read(fd, buf, sizeof buf)) > 0) s.append(buf, static_cast<std::size_t>(n));
  return s;
}

// Runs the built innik; stdout and stderr apart (stderr is small, so
// reading stdout first cannot block the child on a full stderr pipe).
Outcome run_innik(std::vector<std::string> args) {
  int out[2], err[2];
  if (::pipe(out) != 0 || ::pipe(err) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(out[1], 1);
    ::dup2(err[1], 2);
    ::close(out[0]);
    ::close(err[0]);
    std::string program = INNIK_CLI_PATH;
    std::vector<char*> argv{program.data()};
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  ::close(out[1]);
  ::close(err[1]);
  Outcome r;
  r.out = read_all(out[0]);
  r.err = read_all(err[0]);
  ::close(out[0]);
  ::close(err[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

const std::string kPanda = std::string(INNIK_SOURCE_DIR) + "/robots/panda.urdf";

void expect_rejected(const std::vector<std::string>& args, const std::string& keyword) {
  const Outcome r = run_innik(args);
  const std::string all = r.out + r.err;
  SCOPED_TRACE(all);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(all, HasSubstr(keyword));
  EXPECT_EQ(std::count(all.begin(), all.end(), '\n'), 1) << "more than one line";
  EXPECT_THAT(all, Not(HasSubstr("terminate called")));
}

TEST(BenchIkCli, JsonHasOneRowPerSolver) {
  const Outcome r = run_innik({"bench-ik", "--robot", kPanda, "--targets", "20", "--solvers",
                               "bounded-lm,kdl-nr-jl", "--json"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.is_array());
  int measured = 0;
  for (const auto& row : j) {
    ASSERT_TRUE(row.contains("solver"));
    ASSERT_TRUE(row["success"].is_number());
    ASSERT_TRUE(row["mean_ms"].is_number());
    EXPECT_GE(row["success"].get<double>(), 0.0);
    EXPECT_LE(row["success"].get<double>(), 1.0);
    EXPECT_GT(row["mean_ms"].get<double>(), 0.0);
    measured += row["measured"].get<bool>();
  }
  EXPECT_EQ(measured, 2);
  EXPECT_EQ(j[0]["solver"], "bounded-lm+restarts");
  EXPECT_EQ(j[1]["solver"], "kdl-nr-jl");
  EXPECT_EQ(j.size(), 4u);  // and TRAC-IK's two published Panda rows
}

TEST(SolveRobotCli, SolutionsCarryTheirErrorsAndTheLimitsCheck) {
  // FK of Panda at its mid-limit configuration, rounded (so not exact).
  const Outcome r = run_innik({"solve", "--robot", kPanda, "--pose", "0.4,0.1,0.5,0,1,0,0", "-k",
                               "3", "--time-cap-ms", "50", "--json"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_GE(j["solutions"].size(), 1u);
  for (const auto& s : j["solutions"]) {
    ASSERT_TRUE(s["within_limits"].get<bool>());
    if (!s["converged"].get<bool>()) continue;
    EXPECT_LE(s["position_error"].get<double>(), 1e-6);
    EXPECT_LE(s["rotation_error"].get<double>(), 1e-6);
  }
}

TEST(SolveRobotCli, UnreachableTargetIsReportedNotFailed) {
  const Outcome r = run_innik(
      {"solve", "--robot", kPanda, "--pose", "3,0,0.5,1,0,0,0", "--time-cap-ms", "2", "--json"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["converged"], 0);
  ASSERT_EQ(j["solutions"].size(), 1u);
  EXPECT_GT(j["solutions"][0]["position_error"].get<double>(), 1.0);
}

TEST(SpatialCliBadInput, RejectedWithOneLine) {
  expect_rejected({"bench-ik"}, "--robot");
  expect_rejected({"bench-ik", "--robot", "/nonexistent.urdf"}, "nonexistent.urdf");
  expect_rejected({"bench-ik", "--robot", kPanda, "--targets", "0"}, "--targets");
  expect_rejected({"bench-ik", "--robot", kPanda, "--timeout-ms", "-1"}, "--timeout-ms");
  expect_rejected({"bench-ik", "--robot", kPanda, "--solvers", "bounded-lm,trac"}, "--solvers");
  expect_rejected({"solve", "--robot", kPanda, "--pose", "1,2,3"}, "--pose");
  expect_rejected({"solve", "--robot", kPanda, "--pose", "0.4,0,0.5,2,0,0,0"}, "--pose");
  expect_rejected({"solve", "--robot", kPanda, "--pose", "0.4,0,0.5,nan,0,0,0"}, "--pose");
  expect_rejected({"solve", "--robot", kPanda, "--pose", "0.4,0,0.5,1,0,0,0", "--solver", "x"},
                  "--solver");
  expect_rejected({"solve", "--pose", "0.4,0,0.5,1,0,0,0"}, "--robot");
  expect_rejected(
      {"solve", "--robot", kPanda, "--position-only", "--pose", "0.4,0,0.5", "--solver", "kdl-lma"},
      "KDL");
}

}  // namespace
}  // namespace innik
