#include "innik/solve/model_seeded_ik.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "expect_invalid.hpp"
#include "innik/data/dataset.hpp"
#include "innik/robot/urdf.hpp"
#include "innik/solve/solver.hpp"
#include "innik/train/conditional_train.hpp"

namespace innik {
namespace {

std::shared_ptr<const Robot> panda() {
  return load_urdf(std::string(INNIK_SOURCE_DIR) + "/robots/panda.urdf");
}

// A conditional model with small random weights (untrained: its seeds are
// rough, which is what the restart loop must cope with).
std::shared_ptr<const IkModel> rough_model(const std::shared_ptr<const Robot>& robot) {
  ConditionalInnConfig c;
  c.dof = robot->dof();
  c.dim = conditional_width(c.dof);
  c.cond_dim = robot->pose_feature_dim();
  c.blocks = 2;
  c.hidden = 8;
  c.seed = 11;
  auto net = std::make_shared<ConditionalInn<float>>(c);
  const JointPrior prior = JointPrior::uniform(robot->lower_limits(), robot->upper_limits());
  DatasetOptions d;
  d.samples = 2000;
  d.validation = 100;
  d.test = 100;
  fit_condition_normalization(*net, *robot, generate_dataset(*robot, prior, d).train);
  ModelProvenance p;
  p.method = "conditional";
  return std::make_shared<const IkModel>(robot, prior, net, p);
}

Eigen::VectorXd target_of(const Robot& robot) {
  Eigen::VectorXd theta(7);
  theta << 0.4, 0.3, -0.2, -1.7, 0.3, 1.9, 0.6;
  return robot.forward(theta);
}

TEST(ModelSeededIk, PreferredStartsAreTheModelsUnrefinedSeeds) {
  const auto robot = panda();
  const auto model = rough_model(robot);
  ModelSeedOptions o;
  o.starts_per_k = 3;
  o.temperature = 0.5;
  o.seed = 9;
  const auto local = make_model_seeded_ik(model, 1e-6, o);
  EXPECT_EQ(local->name(), "model:conditional");
  const Eigen::VectorXd target = target_of(*robot);
  const std::vector<Eigen::VectorXd> starts = local->preferred_starts(target.data(), 4);
  ASSERT_EQ(starts.size(), 12u);
  SolveOptions s;
  s.refine_seeds = false;
  s.temperature = 0.5;
  s.seed = 9;
  const Solutions want = IkSolver(model, s).solve(target, 12);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(starts[i], want.solutions[i].seed) << i;
}

// The restart loop reaches k distinct exact solutions within the limits,
// and they are the bounded LM's refinements of the model's own seeds
// (IkSolver unrefined, 4·k of them), taken in order, the distinct converged
// ones: no random start was needed (measured: 3 of the first 12 seeds).
TEST(ModelSeededIk, RestartLoopRefinesTheModelsSeeds) {
  const auto robot = panda();
  const auto model = rough_model(robot);
  const double tol = 1e-7;
  const auto local = make_model_seeded_ik(model, tol);
  RestartOptions r;
  r.k = 3;
  r.time_cap = 2.0;  // generous: the test checks results, not speed
  r.tolerance = tol;
  const Eigen::VectorXd target = target_of(*robot);
  const Solutions s = solve_with_restarts(*local, target, r);
  ASSERT_EQ(s.solutions.size(), 3u);
  for (const Solution& x : s.solutions) {
    EXPECT_TRUE(x.converged);
    EXPECT_LE(x.error, tol);
    EXPECT_TRUE(within_robot_limits(*robot, x.joints.data()));
    EXPECT_NEAR((robot->forward(x.joints) - target).head(3).norm(), 0.0, 1e-6);
  }
  SolveOptions unrefined;
  unrefined.refine_seeds = false;
  const Solutions seeds = IkSolver(model, unrefined).solve(target, 12);
  const auto lm = make_bounded_lm_ik(robot, tol, 25);
  std::vector<Solution> want;
  for (const Solution& seed : seeds.solutions) {
    Eigen::VectorXd theta(7);
    const LocalRun run = lm->run(target.data(), seed.seed.data(), theta.data());
    if (run.error > tol || !within_robot_limits(*robot, theta.data())) continue;
    bool distinct = true;
    for (const Solution& w : want) distinct &= (w.joints - theta).cwiseAbs().maxCoeff() > r.distinct;
    if (!distinct) continue;
    Solution w;
    w.seed = seed.seed;
    w.joints = theta;
    want.push_back(w);
    if (want.size() == 3u) break;
  }
  ASSERT_EQ(want.size(), 3u) << "the model's seeds alone gave fewer than k solutions";
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(s.solutions[i].seed, want[i].seed) << i;
    EXPECT_EQ(s.solutions[i].joints, want[i].joints) << i;
  }
}

TEST(ModelSeededIk, RefusesBadArguments) {
  innik::testing::expect_invalid([] { make_model_seeded_ik(nullptr, 1e-6); }, "model");
  const auto model = rough_model(panda());
  ModelSeedOptions o;
  o.starts_per_k = 0;
  innik::testing::expect_invalid([&] { make_model_seeded_ik(model, 1e-6, o); }, "starts_per_k");
  o = {};
  o.temperature = 0;
  innik::testing::expect_invalid([&] { make_model_seeded_ik(model, 1e-6, o); }, "temperature");
}

}  // namespace
}  // namespace innik
