// Conditional models: built and checked without an ex-post network, written
// as format version 2, and version-1 files (with the identity placeholder
// the format once required) still read.
#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>
#include <string>

#include "core/safetensors.hpp"
#include "expect_invalid.hpp"
#include "innik/core/file_error.hpp"
#include "innik/data/dataset.hpp"
#include "innik/model/model.hpp"
#include "innik/robot/urdf.hpp"
#include "innik/solve/solver.hpp"
#include "innik/train/conditional_train.hpp"
#include "tiny_conditional.hpp"

namespace innik {
namespace {

std::shared_ptr<const Robot> planar4() { return std::make_shared<PlanarChain>(paper_arm(4)); }

std::shared_ptr<const Robot> panda() {
  return load_urdf(std::string(INNIK_SOURCE_DIR) + "/robots/panda.urdf");
}

// An untrained network with random weights (so that the round trip and the
// seeds test real values, not the identity), normalised on prior poses.
std::shared_ptr<ConditionalInn<float>> net_for(const Robot& robot, std::uint64_t seed) {
  ConditionalInnConfig c;
  c.dof = robot.dof();
  c.dim = conditional_width(c.dof);
  c.cond_dim = robot.pose_feature_dim();
  c.blocks = 3;
  c.hidden = 16;
  c.seed = seed;
  auto net = std::make_shared<ConditionalInn<float>>(c);
  Rng rng(seed);
  for (Eigen::Index i = 0; i < net->params().size(); ++i) {
    net->params()[i] = static_cast<float>(0.05 * rng.normal());
  }
  DatasetOptions d;
  d.samples = 3000;
  d.validation = 100;
  d.test = 100;
  const JointPrior prior =
      JointPrior::uniform(robot.lower_limits().cwiseMax(-3.0), robot.upper_limits().cwiseMin(3.0));
  fit_condition_normalization(*net, robot, generate_dataset(robot, prior, d).train);
  return net;
}

IkModel conditional_model(std::shared_ptr<const Robot> robot, std::uint64_t seed = 7) {
  ModelProvenance provenance;
  provenance.method = "conditional";
  const auto net = net_for(*robot, seed);
  return IkModel(robot,
                 JointPrior::uniform(robot->lower_limits().cwiseMax(-3.0),
                                     robot->upper_limits().cwiseMin(3.0)),
                 net, provenance);
}

TEST(ConditionalModel, FileIsVersionTwoWithoutAnExPostNetwork) {
  const IkModel model = conditional_model(planar4());
  const detail::TensorFile file = detail::decode_safetensors(encode_model(model), "mem");
  EXPECT_EQ(file.metadata.at("format_version"), "2");
  EXPECT_EQ(file.metadata.count("inn"), 0u);
  EXPECT_EQ(file.metadata.count("density"), 0u);
  EXPECT_EQ(file.metadata.count("conditional"), 1u);
  for (const auto& [name, tensor] : file.tensors) {
    EXPECT_TRUE(name.rfind("cond.", 0) == 0 || name.rfind("prior.", 0) == 0) << name;
  }
  EXPECT_THROW(model.inn(), std::logic_error);
  EXPECT_THROW(model.density(), std::logic_error);
  EXPECT_EQ(model.latent_dim(), 4);
  innik::testing::expect_invalid(
      [&] { model.with_density(std::make_shared<StandardNormal>(2), model.provenance()); },
      "density");
  // An ex-post model is still written as version 1.
  const IkModel expost(planar4(), JointPrior::paper(4), Inn<float>(InnConfig{4, 2, 8, 1, 2.0, 1}),
                       std::make_shared<StandardNormal>(2), ModelProvenance{});
  EXPECT_EQ(detail::decode_safetensors(encode_model(expost), "mem").metadata.at("format_version"),
            "1");
}

// A version-1 conditional file: the ex-post fields of the time (an identity
// block and N(0, I)) beside the conditional network. It loads, and seeds as
// the version-2 file of the same network does.
TEST(ConditionalModel, VersionOneFileWithThePlaceholderStillLoads) {
  const IkModel model = conditional_model(planar4());
  detail::TensorFile v1 = detail::decode_safetensors(encode_model(model), "mem");
  const IkModel placeholder(planar4(), model.prior(), Inn<float>(InnConfig{4, 1, 1, 0, 2.0, 0}),
                            std::make_shared<StandardNormal>(2), model.provenance());
  const detail::TensorFile expost = detail::decode_safetensors(encode_model(placeholder), "mem");
  for (const auto& [name, tensor] : expost.tensors) v1.tensors[name] = tensor;
  v1.metadata["inn"] = expost.metadata.at("inn");
  v1.metadata["density"] = expost.metadata.at("density");
  v1.metadata["format_version"] = "1";
  const auto old =
      std::make_shared<const IkModel>(decode_model(detail::encode_safetensors(v1), "v1.innik"));
  ASSERT_TRUE(old->conditional() != nullptr);
  EXPECT_THROW(old->inn(), std::logic_error);  // the placeholder is dropped
  const auto now = std::make_shared<const IkModel>(decode_model(encode_model(model), "v2.innik"));
  const Eigen::VectorXd pose = model.robot().forward(Eigen::Vector4d(0.3, -0.2, 0.4, 0.1));
  const Solutions a = IkSolver(old).solve(pose, 5), b = IkSolver(now).solve(pose, 5);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(a.solutions[i].seed, b.solutions[i].seed);
  // A version-1 ex-post file without "inn" is still refused by name.
  detail::TensorFile broken = expost;
  broken.metadata.erase("inn");
  try {
    decode_model(detail::encode_safetensors(broken), "broken.innik");
    FAIL() << "loaded an ex-post file without \"inn\"";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("\"inn\" is missing"), std::string::npos) << e.what();
  }
}

// Panda's full pose has 7 numbers for 7 joints: no ex-post latent, but a
// conditional model works (9 pose features, width 8).
TEST(ConditionalModel, FullPoseSpatialModelRoundTripsAndSeedsTheSolver) {
  const auto robot = panda();
  const auto model = std::make_shared<const IkModel>(conditional_model(robot));
  EXPECT_EQ(model->conditional()->cond_dim(), 9);
  const auto loaded =
      std::make_shared<const IkModel>(decode_model(encode_model(*model), "panda.innik", robot));
  EXPECT_EQ(loaded->conditional()->params(), model->conditional()->params());
  EXPECT_EQ(loaded->conditional()->cond_mean(), model->conditional()->cond_mean());
  EXPECT_EQ(loaded->prior().kind(), PriorKind::kUniform);
  Eigen::VectorXd theta(7);
  theta << 0.3, -0.5, 0.2, -1.8, 0.1, 1.5, 0.4;
  const Eigen::VectorXd pose = robot->forward(theta);
  const Solutions a = IkSolver(model).solve(pose, 6), b = IkSolver(loaded).solve(pose, 6);
  int converged = 0;
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(a.solutions[i].seed, b.solutions[i].seed);
    converged += b.solutions[i].converged;
  }
  EXPECT_GE(converged, 1);  // refinement reaches the target from rough seeds
  // The file carries the URDF: loaded alone, the same robot and seeds.
  const auto alone =
      std::make_shared<const IkModel>(decode_model(encode_model(*model), "panda.innik"));
  EXPECT_EQ(alone->robot().id(), robot->id());
  const Solutions c = IkSolver(alone).solve(pose, 6);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(c.solutions[i].seed, a.solutions[i].seed);
  // The ex-post form in the arm's own width has no latent dimension here (9
  // pose features): it needs padding (robot/feature_view.hpp).
  innik::testing::expect_invalid(
      [&] {
        IkModel(robot, model->prior(), Inn<float>(InnConfig{7, 1, 1, 0, 2.0, 0}),
                std::make_shared<StandardNormal>(1), ModelProvenance{});
      },
      "no latent dimension beside 9 pose features");
}

TEST(ConditionalModel, RefusesANetworkThatDoesNotFitTheRobot) {
  const auto robot = panda();
  const auto planar_net = net_for(*planar4(), 3);
  innik::testing::expect_invalid(
      [&] { IkModel(robot, JointPrior::paper(7), planar_net, ModelProvenance{}); }, "conditional");
  innik::testing::expect_invalid(
      [&] {
        IkModel(robot, JointPrior::paper(7), std::shared_ptr<const ConditionalInn<float>>(),
                ModelProvenance{});
      },
      "conditional");
}

// Finite weights so large that the inverse overflows float: the loader
// refuses the file instead of seeding with infinities.
TEST(ConditionalModel, LoaderRefusesANetworkThatOverflowsFloat) {
  const IkModel model = conditional_model(planar4());
  detail::TensorFile file = detail::decode_safetensors(encode_model(model), "mem");
  for (auto& [name, tensor] : file.tensors) {
    if (name.rfind("cond.block", 0) != 0 || name.find("bias") == std::string::npos) continue;
    std::vector<float> v(tensor.bytes.size() / sizeof(float), 3e38f);
    std::memcpy(tensor.bytes.data(), v.data(), tensor.bytes.size());
  }
  try {
    decode_model(detail::encode_safetensors(file), "big.innik");
    FAIL() << "loaded a network that overflows";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("overflow"), std::string::npos) << e.what();
  }
}

// A conditional network of the paper's 4-joint arm after one epoch of
// training (with softflow: the file must carry that flag too).
ConditionalInn<float> trained_planar_net() {
  ConditionalInn<float> net = innik::testing::tiny_conditional_net(true);
  ConditionalTrainOptions t;
  t.softflow_max = 0.02;
  train_conditional(net, innik::testing::tiny_robot(), innik::testing::tiny_data(),
                    innik::testing::tiny_conditional_options(1), t);
  return net;
}

IkModel planar_model(const ConditionalInn<float>& net) {
  ModelProvenance provenance;
  provenance.method = "conditional";
  return IkModel(planar4(), JointPrior::paper(4), std::make_shared<ConditionalInn<float>>(net),
                 provenance);
}

// The file carries the network exactly, and IkSolver seeds from it: equal
// seeds before and after, refined to the tolerance.
TEST(ConditionalModel, RoundTripAndSolverSeeds) {
  const ConditionalInn<float> net = trained_planar_net();
  const auto before = std::make_shared<const IkModel>(planar_model(net));
  const auto after = std::make_shared<const IkModel>(decode_model(encode_model(*before), "mem"));
  ASSERT_TRUE(after->conditional() != nullptr);
  EXPECT_EQ(after->conditional()->params(), net.params());
  EXPECT_EQ(after->conditional()->permutations(), net.permutations());
  EXPECT_EQ(after->conditional()->cond_std(), net.cond_std());
  EXPECT_TRUE(after->conditional()->config().softflow);
  const Eigen::Vector2d pose = innik::testing::tiny_data().test.pose.row(0).transpose();
  const Solutions a = IkSolver(before).solve(pose, 8), b = IkSolver(after).solve(pose, 8);
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(a.solutions[i].seed, b.solutions[i].seed);
    EXPECT_TRUE(b.solutions[i].converged);
  }
  SolveOptions cold;
  cold.temperature = 0.25;
  cold.refine_seeds = false;
  const Solutions t = IkSolver(after, cold).solve(pose, 8);
  EXPECT_NE(t.solutions[0].seed, a.solutions[0].seed);
  SolveOptions bad;
  bad.temperature = 0;
  innik::testing::expect_invalid([&] { IkSolver s(after, bad); }, "temperature");
}

TEST(ConditionalModel, LoaderRefusesAConditionalNetOfTheWrongSize) {
  std::string bytes = encode_model(conditional_model(planar4()));
  const std::string key = "\\\"dof\\\":4";
  const auto at = bytes.find(key);
  ASSERT_NE(at, std::string::npos);
  bytes.replace(at, key.size(), "\\\"dof\\\":5");
  EXPECT_THROW(decode_model(bytes, "mem"), FileError);
}

}  // namespace
}  // namespace innik
