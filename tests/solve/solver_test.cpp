#include "innik/solve/solver.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "expect_invalid.hpp"

#include <cmath>
#include <thread>

#include "innik/robot/urdf.hpp"
#include "innik/train/expost.hpp"
#include "innik/train/train.hpp"

namespace innik {
namespace {

using innik::testing::expect_invalid;

using ::testing::HasSubstr;

// One tiny model for the whole suite: 3 blocks of 32 units, 3 epochs on 2·10^4
// samples of the 4-DOF arm (about a second), trained with the default recipe.
class SolverTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto arm = std::make_shared<PlanarChain>(paper_arm(4));
    DatasetOptions d;
    d.samples = 20000;
    d.validation = 1000;
    d.test = 1000;
    d.seed = 1;
    data_ = new DataSplits(generate_dataset(*arm, JointPrior::paper(4), d));
    InnConfig c;
    c.dim = 4;
    c.blocks = 3;
    c.hidden = 32;
    Inn<float> inn(c);
    TrainOptions o;
    o.weights.reconstruction = 1;
    o.weights.cycle = 1;
    o.epochs = 3;
    o.batch = 200;
    train(inn, *arm, *data_, o);
    model_ = std::make_shared<const IkModel>(
        arm, JointPrior::paper(4), inn,
        fit_expost_density(DensityKind::kGaussian, inn, data_->train), ModelProvenance{});
  }
  static void TearDownTestSuite() {
    delete data_;
    model_.reset();
  }
  static DataSplits* data_;
  static std::shared_ptr<const IkModel> model_;
};
// The tiny model's unrefined RMSE, measured: 0.41 on the first 1000 test
// poses (the test prints it; an untrained network: 1.87). The bound leaves
// room for float differences between CPUs, not for a network that stopped
// learning.
constexpr double kTinyModelRmseBound = 0.6;

DataSplits* SolverTest::data_ = nullptr;
std::shared_ptr<const IkModel> SolverTest::model_;

TEST_F(SolverTest, ReachablePosesConvergeAndReallyReach) {
  const IkSolver solver(model_);
  const PlanarChain arm = paper_arm(4);
  int converged = 0;
  double seed_error2 = 0;
  for (Eigen::Index i = 0; i < 1000; ++i) {
    const Eigen::VectorXd pose = data_->test.pose.row(i).transpose();
    const Solutions s = solver.solve(pose, 1);
    ASSERT_EQ(s.size(), 1);
    const Solution& x = s.solutions[0];
    if (x.converged) {
      ++converged;
      // Hard guard: a reported success reaches its target (recomputed by FK).
      EXPECT_LE((arm.forward(x.joints) - pose).norm(), 1e-9) << "pose " << i;
      EXPECT_NEAR(x.error, (arm.forward(x.joints) - pose).norm(), 1e-15);
    }
    EXPECT_NEAR(x.seed_error, (arm.forward(x.seed) - pose).norm(), 1e-12);
    seed_error2 += x.seed_error * x.seed_error;
  }
  EXPECT_GE(converged, 999);
  // The seeds come from a trained network: refinement would rescue even
  // random seeds (an untrained network converges 1000/1000 too, at an
  // unrefined RMSE of 1.87), so the seeds' own error is what binds it.
  std::printf("[ measured ] tiny model unrefined RMSE %.4f\n", std::sqrt(seed_error2 / 1000));
  EXPECT_LT(std::sqrt(seed_error2 / 1000), kTinyModelRmseBound);
}

TEST_F(SolverTest, SolutionsOfOnePoseStayDistinct) {
  const IkSolver solver(model_);
  const Solutions s = solver.solve(data_->test.pose.row(3).transpose(), 20);
  ASSERT_EQ(s.size(), 20);
  int distinct_pairs = 0, pairs = 0;
  for (int i = 0; i < 20; ++i) {
    for (int j = i + 1; j < 20; ++j) {
      ++pairs;
      distinct_pairs += (s.solutions[i].joints - s.solutions[j].joints).norm() > 1e-3;
    }
  }
  EXPECT_GE(distinct_pairs, pairs * 9 / 10);
  EXPECT_EQ(s.num_converged(), 20);
  EXPECT_LT(s.rmse_unrefined(), kTinyModelRmseBound);  // seeds of a trained network
}

TEST_F(SolverTest, WithoutRefinementSolutionsAreTheSeeds) {
  SolveOptions o;
  o.refine_seeds = false;
  const IkSolver solver(model_, o);
  const Solutions s = solver.solve(data_->test.pose.row(0).transpose(), 5);
  for (const Solution& x : s.solutions) {
    EXPECT_EQ(x.joints, x.seed);
    EXPECT_EQ(x.error, x.seed_error);
    EXPECT_EQ(x.iterations, 0);
  }
  EXPECT_EQ(s.rmse_refined(), s.rmse_unrefined());
}

TEST_F(SolverTest, OutOfReachIsFlaggedNotAnError) {
  const IkSolver solver(model_);
  Eigen::Vector2d far(10.0, 0.0);
  const Solutions s = solver.solve(far, 4);
  for (const Solution& x : s.solutions) {
    EXPECT_FALSE(x.converged);
    EXPECT_TRUE(x.joints.allFinite());
    EXPECT_GE(x.error, 10.0 - 2.5 - 1e-9);  // no configuration gets closer than 7.5
  }
}

TEST_F(SolverTest, SameSeedSameSolutionsOtherSeedOthers) {
  const Eigen::VectorXd pose = data_->test.pose.row(7).transpose();
  const Solutions a = IkSolver(model_).solve(pose, 6);
  const Solutions b = IkSolver(model_).solve(pose, 6);
  SolveOptions o;
  o.seed = 99;
  const Solutions c = IkSolver(model_, o).solve(pose, 6);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(a.solutions[i].seed, b.solutions[i].seed);
    EXPECT_EQ(a.solutions[i].joints, b.solutions[i].joints);
  }
  EXPECT_NE(a.solutions[0].seed, c.solutions[0].seed);
}

TEST_F(SolverTest, ConcurrentAndBatchEqualSerial) {
  const IkSolver solver(model_);
  const RowMatrixXd poses = data_->test.pose.topRows(40);
  std::vector<Solutions> serial;
  for (Eigen::Index i = 0; i < poses.rows(); ++i)
    serial.push_back(solver.solve(poses.row(i).transpose(), 5));
  std::vector<Solutions> threaded(poses.rows());
  std::vector<std::thread> pool;
  for (int t = 0; t < 4; ++t) {
    pool.emplace_back([&, t] {
      for (Eigen::Index i = t; i < poses.rows(); i += 4)
        threaded[i] = solver.solve(poses.row(i).transpose(), 5);
    });
  }
  for (auto& th : pool) th.join();
  const std::vector<Solutions> batch = solver.solve_batch(poses, 5, 2);
  for (Eigen::Index i = 0; i < poses.rows(); ++i) {
    for (int j = 0; j < 5; ++j) {
      EXPECT_EQ(threaded[i].solutions[j].joints, serial[i].solutions[j].joints);
      EXPECT_EQ(batch[i].solutions[j].joints, serial[i].solutions[j].joints);
      EXPECT_EQ(batch[i].solutions[j].seed, serial[i].solutions[j].seed);
    }
  }
}

TEST_F(SolverTest, AReusedWorkspaceFollowsTheModelItServes) {
  // The tiny trained model and a committed one of another width, in turns
  // on one workspace (and on solve()'s per-thread one): each call equals a
  // call on a fresh workspace.
  auto other = std::make_shared<IkModel>(
      load_model(std::string(INNIK_SOURCE_DIR) + "/models/planar4-expost.innik"));
  ASSERT_NE(other->inn().config().hidden, model_->inn().config().hidden);
  ASSERT_NE(other->inn().config().blocks, model_->inn().config().blocks);
  const IkSolver a(model_), b(other);
  SolveWorkspace ws;
  Solutions out;
  const Eigen::Vector2d pose(1.2, 0.9);
  for (int round = 0; round < 2; ++round) {
    for (const IkSolver* s : {&a, &b}) {
      s->solve(pose, 6, out, ws);
      SolveWorkspace fresh_ws;
      Solutions fresh;
      s->solve(pose, 6, fresh, fresh_ws);
      const Solutions returned = s->solve(pose, 6);
      for (int i = 0; i < 6; ++i) {
        EXPECT_EQ(out.solutions[i].seed, fresh.solutions[i].seed);
        EXPECT_EQ(returned.solutions[i].seed, fresh.solutions[i].seed);
        EXPECT_EQ(out.solutions[i].joints, fresh.solutions[i].joints);
      }
    }
  }
}

// Poses exactly on the boundary of reach (only the stretched arm reaches
// them), at the base, and a hair beyond reach: solve returns k finite
// solutions for each; the reachable ones are reached, the one beyond is
// flagged and ends at the closest point.
TEST_F(SolverTest, BoundaryBaseAndJustBeyondReach) {
  const IkSolver solver(model_);
  const double r = paper_arm(4).reach();
  const double c = std::cos(0.7), s = std::sin(0.7);
  struct Target {
    Eigen::Vector2d pose;
    double max_error;
    bool reachable;
  };
  const Target targets[] = {{{r, 0.0}, 1e-4, true},
                            {{r * c, r * s}, 1e-4, true},
                            {{0.0, 0.0}, 1e-9, true},
                            {{r * (1 + 1e-9), 0.0}, 1e-4, false}};
  for (const Target& t : targets) {
    SCOPED_TRACE(::testing::Message() << "pose " << t.pose.transpose());
    const Solutions sols = solver.solve(t.pose, 5);
    ASSERT_EQ(sols.size(), 5);
    for (const Solution& x : sols.solutions) {
      EXPECT_TRUE(x.joints.allFinite());
      EXPECT_TRUE(x.seed.allFinite());
      EXPECT_TRUE(std::isfinite(x.error));
      EXPECT_LT(x.error, t.max_error);
      if (!t.reachable) {
        EXPECT_FALSE(x.converged);
      }
    }
  }
}

TEST_F(SolverTest, BadInputNamesTheArgument) {
  const IkSolver solver(model_);
  expect_invalid([&] { solver.solve(Eigen::Vector2d(NAN, 0), 3); }, "pose[0]");
  expect_invalid([&] { solver.solve(Eigen::Vector2d(0, INFINITY), 3); }, "pose[1]");
  expect_invalid([&] { solver.solve(Eigen::Vector3d(1, 0, 0), 3); }, "pose");
  expect_invalid([&] { solver.solve(Eigen::VectorXd(1), 3); }, "pose");
  expect_invalid([&] { solver.solve(Eigen::Vector2d(1, 0), 0); }, "k");
  expect_invalid([&] { solver.solve(Eigen::Vector2d(1, 0), -3); }, "k");
  expect_invalid([&] { solver.solve(Eigen::Vector2d(1, 0), kMaxSolutions + 1); }, "k");
  expect_invalid([&] { solver.solve_batch(RowMatrixXd::Zero(3, 2), 0); }, "k");
  expect_invalid([&] { solver.solve_batch(RowMatrixXd::Zero(3, 3), 2); }, "poses");
  expect_invalid([&] { IkSolver(model_, paper_arm(5)); }, "model");
  expect_invalid([&] { IkSolver(model_, PlanarChain({0.5, 0.5, 0.5, 0.9})); }, "model");
  expect_invalid([&] { IkSolver(nullptr); }, "model");
  // Beyond the float network's range the seeds were NaN (1e39), now refused.
  expect_invalid([&] { solver.solve(Eigen::Vector2d(1e39, 0), 3); }, "pose[0]");
  expect_invalid([&] { solver.solve(Eigen::Vector2d(0, -2e6), 3); }, "pose[1]");
  SolveOptions bad;
  bad.refine.tolerance = -1;
  EXPECT_THROW(IkSolver(model_, bad), std::invalid_argument);
  SolveOptions hot;
  hot.temperature = 1e300;
  expect_invalid([&] { IkSolver(model_, hot); }, "temperature");
  hot.temperature = kMaxTemperature;
  EXPECT_NO_THROW(IkSolver(model_, hot));
  EXPECT_NO_THROW(IkSolver(model_, paper_arm(4)));
}

// A padded ex-post model (Panda's full pose: width 10, 9 pose features, one
// latent; robot/feature_view.hpp) whose blocks are the identity and whose
// permutations are too: the inverse of [features(x*), z] is itself, so each
// seed is the first 7 features of the pose, whatever z was drawn.
TEST(PaddedSolver, SeedsAreTheFirstJointsOfTheInverseOfTheFeatures) {
  const std::shared_ptr<const Robot> robot =
      load_urdf(std::string(INNIK_SOURCE_DIR) + "/robots/panda.urdf", UrdfOptions{});
  InnConfig c;
  c.dim = 10;
  c.blocks = 2;
  c.hidden = 8;
  Inn<float> inn(c);  // last subnet layers zero: each block is the identity
  inn.set_permutations({{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}});
  const auto model = std::make_shared<const IkModel>(
      robot, JointPrior::uniform(robot->lower_limits(), robot->upper_limits()), inn,
      std::make_shared<Gaussian>(Eigen::VectorXd::Constant(1, 0.5), Eigen::MatrixXd::Identity(1, 1)),
      ModelProvenance{});
  EXPECT_EQ(model->network_width(), 10);
  EXPECT_EQ(model->latent_dim(), 1);
  SolveOptions o;
  o.refine_seeds = false;
  const Eigen::VectorXd theta = (Eigen::VectorXd(7) << 0.2, -0.4, 0.3, -1.9, 0.1, 1.6, -0.5).finished();
  const Eigen::VectorXd pose = robot->forward(theta);
  Eigen::VectorXd features(9);
  robot->pose_features(pose.data(), features.data());
  const Solutions s = IkSolver(model, o).solve(pose, 3);
  for (const Solution& x : s.solutions) {
    ASSERT_EQ(x.seed.size(), 7);
    EXPECT_LT((x.seed - features.head(7)).cwiseAbs().maxCoeff(), 1e-6);
  }
  // A network for the unpadded width does not fit the full pose.
  InnConfig narrow = c;
  narrow.dim = 9;
  expect_invalid(
      [&] {
        IkModel(robot, JointPrior::uniform(robot->lower_limits(), robot->upper_limits()),
                Inn<float>(narrow), std::make_shared<StandardNormal>(1), ModelProvenance{});
      },
      "inn");
}

}  // namespace
}  // namespace innik
