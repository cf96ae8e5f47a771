// The model-free spatial commands as real processes: bench-ik's JSON shape,
// solve --robot's per-solution errors, and bad input (exit 2, one line).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "innik/eval/bench_ik.hpp"
#include "innik/robot/urdf.hpp"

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

// KDL's LMA solver in the innik binary: it aborted in its destructor
// ("double free or corruption") while the binary exported its Eigen
// instances to KDL's library (lib/CMakeLists.txt, -fvisibility=hidden).
TEST(BenchIkCli, KdlLmaRunsToTheEnd) {
  const Outcome r = run_innik({"bench-ik", "--robot", kPanda, "--targets", "30", "--solvers",
                               "kdl-lma,kdl-nr-jl", "--json"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j[0]["solver"], "kdl-lma+restarts");
  EXPECT_EQ(j[1]["solver"], "kdl-nr-jl");
}

// All k solutions converge (bounded LM on Panda: well within the cap), and
// each one's printed errors and limits check are those its joints give,
// recomputed here from the robot's pose error.
TEST(SolveRobotCli, SolutionsCarryTheirErrorsAndTheLimitsCheck) {
  // FK of Panda at its mid-limit configuration, rounded (so not exact).
  const Outcome r = run_innik({"solve", "--robot", kPanda, "--pose", "0.4,0.1,0.5,0,1,0,0", "-k",
                               "3", "--time-cap-ms", "200", "--json"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["converged"], 3);
  ASSERT_EQ(j["solutions"].size(), 3u);
  const auto robot = load_urdf(kPanda);
  const std::vector<double> pose = j["pose"].get<std::vector<double>>();
  for (const auto& s : j["solutions"]) {
    const std::vector<double> joints = s["joints"].get<std::vector<double>>();
    ASSERT_EQ(joints.size(), 7u);
    double position = -1, rotation = -1;
    split_pose_error(*robot, joints.data(), pose.data(), &position, &rotation);
    EXPECT_NEAR(s["position_error"].get<double>(), position, 1e-15);
    EXPECT_NEAR(s["rotation_error"].get<double>(), rotation, 1e-15);
    EXPECT_NEAR(s["error"].get<double>(), std::hypot(position, rotation), 1e-15);
    EXPECT_EQ(s["within_limits"].get<bool>(), within_robot_limits(*robot, joints.data()));
    EXPECT_TRUE(s["within_limits"].get<bool>());
    EXPECT_TRUE(s["converged"].get<bool>());
    EXPECT_LE(position, 1e-6);
    EXPECT_LE(rotation, 1e-6);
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

nlohmann::json solve_json(std::vector<std::string> extra) {
  std::vector<std::string> args{
      "solve",         "--robot", kPanda,  "--pose", "0.4,0.1,0.5,0,1,0,0",
      "--time-cap-ms", "200",     "--json"};
  args.insert(args.end(), extra.begin(), extra.end());
  const Outcome r = run_innik(args);
  EXPECT_EQ(r.status, 0) << r.err;
  return r.status == 0 ? nlohmann::json::parse(r.out) : nlohmann::json::object();
}

// Every converged solution is exact and within the limits.
void expect_exact(const nlohmann::json& j, int at_least) {
  int converged = 0;
  for (const auto& s : j["solutions"]) {
    EXPECT_TRUE(s["within_limits"].get<bool>());
    if (!s["converged"].get<bool>()) continue;
    ++converged;
    EXPECT_LE(s["position_error"].get<double>(), 1e-6);
    EXPECT_LE(s["rotation_error"].get<double>(), 1e-6);
  }
  EXPECT_GE(converged, at_least);
}

// --backend and --seed-pull run refine() with them (its backend named in
// local_method) for our refinement, bounded-lm and lookup.
TEST(SolveRobotCli, BackendAndSeedPullAreHonoured) {
  auto j = solve_json({"-k", "2"});
  EXPECT_EQ(j["local_method"], "bounded-lm");
  j = solve_json({"-k", "2", "--backend", "ceres"});
  EXPECT_EQ(j["local_method"], "refine-ceres");
  expect_exact(j, 2);
  j = solve_json({"-k", "2", "--seed-pull", "0.1"});
  EXPECT_EQ(j["local_method"], "refine-bounded");
  expect_exact(j, 2);
  j = solve_json({"-k", "2", "--solver", "lookup", "--lookup-rows", "5000", "--backend", "ceres",
                  "--seed-pull", "0.1"});
  EXPECT_EQ(j["local_method"], "lookup+refine-ceres");
  expect_exact(j, 2);
}

// --no-refine with lookup: the table's k nearest rows as they are
// (joints = seed, 0 iterations, their own errors); the refined lookup's
// first start is the nearest of them.
TEST(SolveRobotCli, NoRefineGivesTheLookupRowsUnrefined) {
  const auto rows =
      solve_json({"-k", "8", "--solver", "lookup", "--lookup-rows", "5000", "--no-refine"});
  ASSERT_EQ(rows["solutions"].size(), 8u);
  double largest = 0;  // unrefined rows miss the target
  for (const auto& s : rows["solutions"]) {
    EXPECT_EQ(s["joints"], s["seed"]);
    EXPECT_EQ(s["iterations"], 0);
    EXPECT_TRUE(s["within_limits"].get<bool>());
    EXPECT_GT(s["position_error"].get<double>(), 0.0);
    largest = std::max(largest, s["error"].get<double>());
  }
  EXPECT_GT(largest, 1e-6);
  for (std::size_t i = 1; i < 8; ++i) {  // eight different rows
    EXPECT_NE(rows["solutions"][i]["joints"], rows["solutions"][i - 1]["joints"]);
  }
  const auto refined = solve_json({"-k", "1", "--solver", "lookup", "--lookup-rows", "5000"});
  ASSERT_EQ(refined["solutions"].size(), 1u);
  expect_exact(refined, 1);
  EXPECT_EQ(refined["solutions"][0]["seed"], rows["solutions"][0]["seed"]);
}

TEST(SolveRobotCli, RefinementSettingsWithoutAMeaningAreRefused) {
  const std::vector<std::string> base{"solve", "--robot", kPanda, "--pose", "0.4,0,0.5,1,0,0,0"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  expect_rejected(with({"--solver", "newton", "--backend", "ceres"}), "--backend");
  expect_rejected(with({"--solver", "slsqp", "--seed-pull", "0.1"}), "--seed-pull");
  expect_rejected(with({"--solver", "kdl-lma", "--no-refine"}), "--no-refine");
  expect_rejected(with({"--no-refine"}), "--no-refine");      // bounded-lm's random starts
  expect_rejected(with({"--backend", "tiny"}), "--backend");  // no bounds, Panda has limits
  expect_rejected(with({"--backend", "fast"}), "--backend");
  expect_rejected(with({"--seed-pull", "-1"}), "--seed-pull");
  expect_rejected(with({"--solver", "lookup", "--lookup-rows", "0"}), "--lookup-rows");
  expect_rejected(with({"--solver", "lookup", "--lookup-starts-per-k", "0"}),
                  "--lookup-starts-per-k");
  expect_rejected(with({"--solver", "lookup", "--lookup-rows", "5", "--no-refine", "-k", "6"}),
                  "-k");
}

// compare --robot's lookup row reports its table's size and memory.
TEST(CompareRobotCli, LookupRowCarriesItsTableMemory) {
  const Outcome r =
      run_innik({"compare", "--robot", kPanda, "--solvers", "bounded-lm,lookup", "--lookup-rows",
                 "2000", "--poses", "5", "-k", "2", "--time-cap-ms", "20", "--json"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 2u);
  EXPECT_FALSE(j[0].contains("memory_bytes"));
  EXPECT_EQ(j[1]["solver"], "lookup");
  EXPECT_EQ(j[1]["table_rows"], 2000);
  EXPECT_GE(j[1]["memory_bytes"].get<double>(), 2000.0 * (7 + 9) * 8);
  EXPECT_GE(j[1]["success"].get<double>(), 0.8);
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
// fk prints the pose as --pose reads it; solve --near starts there and
// returns the configuration itself first (it is an exact solution).
TEST(FkCli, PoseRoundTripsThroughSolveNear) {
  const std::string q = "0.3,-0.4,0.2,-2.0,0.1,1.6,0.5";
  const Outcome fk = run_innik({"fk", "--robot", kPanda, "--joints", q});
  ASSERT_EQ(fk.status, 0) << fk.err;
  const std::string pose = fk.out.substr(0, fk.out.find('\n'));
  const auto robot = load_urdf(kPanda);
  const Eigen::VectorXd theta =
      (Eigen::VectorXd(7) << 0.3, -0.4, 0.2, -2.0, 0.1, 1.6, 0.5).finished();
  const Eigen::VectorXd expected = robot->forward(theta);
  std::vector<double> printed;
  std::size_t at = 0;
  while (at <= pose.size()) {
    const std::size_t comma = std::min(pose.find(',', at), pose.size());
    printed.push_back(std::stod(pose.substr(at, comma - at)));
    at = comma + 1;
  }
  ASSERT_EQ(printed.size(), 7u);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(printed[i], expected[i]) << i;  // %.17g: exact

  const Outcome near = run_innik({"solve", "--robot", kPanda, "--pose", pose, "--near", q, "-k",
                                  "3", "--time-cap-ms", "200", "--json"});
  ASSERT_EQ(near.status, 0) << near.err;
  const auto j = nlohmann::json::parse(near.out);
  ASSERT_GE(j["solutions"].size(), 1u);
  const std::vector<double> first = j["solutions"][0]["joints"].get<std::vector<double>>();
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(first[i], theta[i], 1e-6) << i;
  double last = -1;
  for (const auto& x : j["solutions"]) {
    EXPECT_TRUE(x["converged"].get<bool>());
    EXPECT_GE(x["distance_to_near"].get<double>(), last);  // nearest first
    last = x["distance_to_near"].get<double>();
  }
  EXPECT_EQ(j["termination"], "found-k");
  expect_rejected({"fk", "--robot", kPanda, "--joints", "0,0,0"}, "--joints");
  expect_rejected({"fk", "--robot", kPanda, "--joints", "0,0,0,nan,0,0,0"}, "--joints");
  expect_rejected({"solve", "--robot", kPanda, "--pose", pose, "--near", "1,2"}, "--near");
  expect_rejected({"solve", "--robot", kPanda, "--pose", pose, "--near", q, "--backend", "ceres"},
                  "--backend");
}

TEST(BenchIkCli, NearProtocolFindsTheNearbySolution) {
  const Outcome r =
      run_innik({"bench-ik", "--robot", kPanda, "--near", "0.1", "--targets", "300", "--json"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["targets"], 300);
  EXPECT_GE(j["share_near"].get<double>(), 0.99);
  EXPECT_GE(j["converged"].get<int>(), 297);
  expect_rejected({"bench-ik", "--robot", kPanda, "--near", "0.1", "--solvers", "newton"},
                  "--near");
}

TEST(CompareRobotCli, PlanarSettingsAreRefused) {
  for (const char* option : {"--radius", "--reference-samples"}) {
    expect_rejected({"compare", "--robot", kPanda, option, "5000", "--poses", "2"}, option);
  }
  expect_rejected({"compare", "--robot", kPanda, "--csv", "--poses", "2"}, "--csv");
  expect_rejected({"compare", "--robot", kPanda, "--temperature", "0.5", "--poses", "2"},
                  "--temperature");
}

}  // namespace innik
