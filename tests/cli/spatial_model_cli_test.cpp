// Learned models of spatial robots through the command line: innik train
// --robot (conditional and ex-post on Panda's full pose, ex-post on its
// position), innik
// eval --robot, and the refusals of commands that need an ex-post model.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_process.hpp"
#include "innik/data/dataset.hpp"
#include "innik/eval/spatial_errors.hpp"
#include "innik/model/model.hpp"
#include "innik/nn/inn_batch.hpp"
#include "innik/core/random.hpp"
#include "innik/robot/prior.hpp"
#include "innik/robot/urdf.hpp"

namespace innik {
namespace {

using ::testing::HasSubstr;

const std::string kPanda = std::string(INNIK_SOURCE_DIR) + "/robots/panda.urdf";

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "/" + name + std::to_string(::getpid()) + ".innik";
}

// The JSON object printed last on stdout+stderr (progress lines come first).
nlohmann::json last_json(const std::string& output) {
  return nlohmann::json::parse(output.substr(output.find('{')));
}

// Seconds of training: 2 (or `epochs`) epochs of 8000 Panda poses.
std::string train_panda(const std::string& method, bool position_only,
                        const std::string& epochs = "2") {
  const std::string out = temp_path("panda-" + method + (position_only ? "-pos" : ""));
  std::vector<std::string> args = {"train", "--robot",  kPanda, "--method", method,  "--hidden",
                                   "32",    "--blocks", "3",    "--epochs", epochs,  "--samples",
                                   "10000", "--batch",  "200",  "--quiet",  "--out", out};
  if (position_only) args.push_back("--position-only");
  const Outcome r = run_innik(args);
  EXPECT_EQ(r.status, 0) << r.output;
  return out;
}

TEST(SpatialModelCli, ConditionalOnTheFullPoseTrainsEvaluatesAndRefines) {
  const std::string model = train_panda("conditional", false, "30");
  const Outcome r = run_innik({"eval", "--model", model, "--robot", kPanda, "--poses", "20",
                               "--samples-per-pose", "4", "--mmd-poses", "5",
                               "--reference-solutions", "50", "--json"});
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json j = last_json(r.output);
  EXPECT_EQ(j.at("method"), "conditional");
  EXPECT_EQ(j.at("test_poses"), 20);
  // The figures are the library's for the same test split and seeds.
  const std::shared_ptr<const Robot> robot = load_urdf(kPanda);
  const auto loaded = std::make_shared<const IkModel>(load_model(model, robot));
  const DataSplits data =
      generate_dataset(*robot, loaded->prior(), loaded->provenance().dataset->options());
  const SpatialErrorStats want =
      spatial_seed_errors(IkSolver(loaded), data.test.pose.topRows(20), 4);
  EXPECT_NEAR(j.at("unrefined_position_mm").at("mean").get<double>(), 1e3 * want.position.mean,
              1e-9);
  EXPECT_NEAR(j.at("unrefined_rotation_deg").at("p95").get<double>(),
              want.rotation.p95 * 180 / M_PI, 1e-9);
  EXPECT_EQ(j.at("unrefined_within_limits").get<double>(), want.within_limits);
  // Three seconds of training move the seeds toward the targets and into
  // the limits (measured on these 20 poses × 4: 538 mm, 58 % within the
  // limits, refined success 0.8; the same network untrained, --lr 1e-12:
  // 718 mm, 18 %, 0.51).
  EXPECT_LT(j.at("unrefined_position_mm").at("mean").get<double>(), 640.0);
  EXPECT_GT(want.within_limits, 0.4);
  EXPECT_GT(j.at("refined_success").get<double>(), 0.65);
  // Posterior MMD against restart references on the first 5 poses: a
  // second restart sample is the floor (noisy at k = 4: measured -0.14);
  // seconds-trained seeds lie far above it (0.18).
  const nlohmann::json& mmd = j.at("posterior_mmd");
  EXPECT_EQ(mmd.at("poses"), 5);
  EXPECT_EQ(mmd.at("mean_reference_size").get<double>(), 50.0);
  EXPECT_EQ(mmd.at("unrefined").at("targets"), 5);
  EXPECT_GT(mmd.at("unrefined").at("mmd").get<double>(),
            mmd.at("restart_floor").at("mmd").get<double>() + 0.15);
  // The file carries its URDF; another task is refused, naming --robot.
  expect_rejected({"eval", "--model", model, "--robot", kPanda, "--position-only"}, "--robot");
  // The latents of a conditional model are not an ex-post density's.
  expect_rejected({"refit", "--model", model, "--density", "gaussian", "--out", temp_path("refit")},
                  "conditional");
  std::remove(model.c_str());
}

// The mean position error (mm) of joint vectors drawn uniformly within the
// limits against the test poses: what a seeder that learned nothing scores.
double random_position_error_mm(const Robot& robot, const RowMatrixXd& poses) {
  const JointPrior prior = JointPrior::uniform(robot.lower_limits(), robot.upper_limits());
  Rng rng(3);
  RowMatrixXd thetas(poses.rows(), robot.dof());
  for (Eigen::Index i = 0; i < poses.rows(); ++i) prior.sample(rng, thetas.row(i).data());
  return 1e3 * spatial_error_stats(robot, thetas, poses).position.mean;
}

// The paper's ex-post INN on Panda's full pose: θ padded to width 10 (9
// pose features and one latent, the solution set's dimension); its seeds
// come from inverting [features(x*), z].
TEST(SpatialModelCli, ExPostOnTheFullPoseIsPaddedToFeaturesAndOneLatent) {
  expect_rejected({"train", "--robot", kPanda, "--method", "expost", "--width", "9", "--out",
                   temp_path("x")},
                  "--width");
  const std::string model = train_panda("expost", false, "30");
  const std::shared_ptr<const Robot> robot = load_urdf(kPanda);
  const IkModel loaded = load_model(model, robot);
  EXPECT_EQ(loaded.network_width(), 10);
  EXPECT_EQ(loaded.latent_dim(), 1);
  const Outcome r = run_innik({"eval", "--model", model, "--robot", kPanda, "--poses", "200",
                               "--samples-per-pose", "2", "--mmd-poses", "0", "--json"});
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json j = last_json(r.output);
  EXPECT_EQ(j.at("method"), "expost");
  EXPECT_FALSE(j.at("unrefined_rotation_deg").is_null());
  EXPECT_TRUE(j.at("posterior_mmd").at("unrefined").is_null());
  // Three seconds of training already place the seeds closer than random
  // joint vectors within the limits (measured: 648 mm against 815 mm); the
  // padding itself is checked exactly in solver_test (PaddedSolver).
  const DataSplits data =
      generate_dataset(*robot, loaded.prior(), loaded.provenance().dataset->options());
  const double random_mm = random_position_error_mm(*robot, data.test.pose.topRows(200));
  EXPECT_LT(j.at("unrefined_position_mm").at("mean").get<double>(), random_mm);
  std::remove(model.c_str());
}

// The ex-post network starts fitting the forward map θ → position within
// seconds (test RMSE of g_x(θ) against the pose: 1.32 m after these 2
// epochs, 3.34 m untrained, where g_x(θ) is three of the joint angles); its
// inverse lags behind, so eval's seed errors do not move yet (798 mm
// trained, 711 mm untrained, over 200 poses). eval reports the library's
// seed errors for that model.
TEST(SpatialModelCli, ExPostTrainsOnThePosition) {
  expect_rejected({"train", "--robot", kPanda, "--dof", "5", "--out", temp_path("x")}, "--dof");
  expect_rejected({"train", "--position-only", "--out", temp_path("x")}, "--robot");
  const std::string model = train_panda("expost", true);
  const Outcome r = run_innik({"eval", "--model", model, "--robot", kPanda, "--position-only",
                               "--poses", "10", "--samples-per-pose", "2", "--json"});
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json j = last_json(r.output);
  EXPECT_TRUE(j.at("unrefined_rotation_deg").is_null());
  UrdfOptions position;
  position.task = PoseTask::kPosition;
  const std::shared_ptr<const Robot> robot = load_urdf(kPanda, position);
  const auto loaded = std::make_shared<const IkModel>(load_model(model, robot));
  ASSERT_EQ(loaded->network_width(), 7);  // position features need no padding
  const DataSplits data =
      generate_dataset(*robot, loaded->prior(), loaded->provenance().dataset->options());
  const RowMatrixXd x = forward_inn(loaded->inn(), data.test.theta).leftCols(3);
  const double forward_rmse =
      std::sqrt((x - data.test.pose).rowwise().squaredNorm().mean());
  EXPECT_LT(forward_rmse, 2.0);
  const SpatialErrorStats want =
      spatial_seed_errors(IkSolver(loaded), data.test.pose.topRows(10), 2);
  EXPECT_NEAR(j.at("unrefined_position_mm").at("mean").get<double>(), 1e3 * want.position.mean,
              1e-9);
  EXPECT_GT(want.position.mean, 0.0);
  // The same model with the full-pose task is another robot.
  expect_rejected({"eval", "--model", model, "--robot", kPanda}, "another URDF");
  std::remove(model.c_str());
}

}  // namespace
}  // namespace innik
