// The model file's round trips and layout, and IkModel's own checks. Bad
// files: model_bad_file_test.cpp.
#include "innik/model/model.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "expect_invalid.hpp"
#include "model_fixtures.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/safetensors.hpp"
#include "innik/core/file_error.hpp"
#include "innik/core/version.hpp"
#include "innik/density/gaussian_mixture.hpp"
#include "innik/robot/urdf.hpp"
#include "innik/solve/solver.hpp"

namespace innik {
namespace {

using detail::DType;
using detail::TensorFile;
using innik::testing::expect_file_error;
using innik::testing::expect_invalid;
using innik::testing::expect_same_model;
using innik::testing::kInf;
using innik::testing::kPath;
using innik::testing::make_model;
using innik::testing::panda_model;
using innik::testing::panda_position_chain;
using innik::testing::round_trip;
using innik::testing::same_bits;
using innik::testing::temp_path;
using innik::testing::with_inn;
using ::testing::HasSubstr;

// ------------------------------------------------------------- round trips

TEST(ModelFile, SaveLoadRoundTripIsExact) {
  const IkModel model = make_model(4, DensityKind::kGaussian);
  const std::string path = temp_path("arm4.innik");
  save_model(path, model);
  const IkModel loaded = load_model(path);
  expect_same_model(model, loaded);
  std::remove(path.c_str());
}

TEST(ModelFile, RoundTripWithJointLimits) {
  const IkModel model = make_model(4, DensityKind::kGaussian, /*limits=*/true);
  ASSERT_TRUE(model.prior().has_limits());
  const IkModel loaded = round_trip(model);
  expect_same_model(model, loaded);
  EXPECT_EQ(loaded.prior().lower()[0], -kInf);
  EXPECT_EQ(loaded.prior().upper()[1], kInf);
  EXPECT_EQ(loaded.prior().lower()[1], -1.5);
}

TEST(ModelFile, RoundTripOfEveryDensityKind) {
  for (const DensityKind kind :
       {DensityKind::kStandardNormal, DensityKind::kGaussian, DensityKind::kConditionalGaussian,
        DensityKind::kGaussianMixture, DensityKind::kConditionalGaussianMixture}) {
    SCOPED_TRACE(density_kind_name(kind));
    const IkModel model = make_model(4, kind);
    expect_same_model(model, round_trip(model));
  }
}

// A fitted mixture survives the file bit for bit: parameters, log_prob and
// draws (500 of them, so that every component is drawn from).
TEST(ModelFile, MixtureRoundTripSamplesBitExactly) {
  for (const DensityKind kind :
       {DensityKind::kGaussianMixture, DensityKind::kConditionalGaussianMixture}) {
    SCOPED_TRACE(density_kind_name(kind));
    const IkModel model = make_model(5, kind, /*limits=*/false, /*seed=*/4);
    const IkModel loaded = round_trip(model);
    expect_same_model(model, loaded);
    const TensorFile file = detail::decode_safetensors(encode_model(model), kPath);
    EXPECT_EQ(file.metadata.at("density"), density_kind_name(kind));
    EXPECT_EQ(file.tensors.at("density.weights").shape[0],
              kind == DensityKind::kGaussianMixture ? 3 : 2);
    const Eigen::VectorXd pose = model.density().conditional()
                                     ? Eigen::VectorXd(Eigen::Vector2d(0.9, -0.4))
                                     : Eigen::VectorXd();
    Rng ra(11), rb(11);
    const RowMatrixXd a = model.density().sample(ra, 500, pose);
    const RowMatrixXd b = loaded.density().sample(rb, 500, pose);
    ASSERT_EQ(a.rows(), 500);
    EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(double) * a.size()), 0);
    for (int i = 0; i < 5; ++i) {
      EXPECT_EQ(model.density().log_prob(a.row(i).data(), pose.data()),
                loaded.density().log_prob(a.row(i).data(), pose.data()));
    }
  }
}

TEST(ModelFile, RoundTripOddDimension) {
  for (const DensityKind kind : {DensityKind::kGaussian, DensityKind::kConditionalGaussian}) {
    SCOPED_TRACE(density_kind_name(kind));
    const IkModel model = make_model(5, kind, /*limits=*/true, /*seed=*/3);
    const IkModel loaded = round_trip(model);
    expect_same_model(model, loaded);
    EXPECT_EQ(loaded.latent_dim(), 3);
  }
}

TEST(ModelFile, RoundTripOtherInnShapes) {
  const IkModel base = make_model(6, DensityKind::kGaussian);
  InnConfig config = base.inn().config();
  config.blocks = 1;  // no permutations at all
  config.hidden_layers = 0;
  config.seed = std::numeric_limits<std::uint64_t>::max();
  Inn<float> inn(config);
  Rng rng(5);
  for (float& p : inn.params()) p = static_cast<float>(rng.normal());
  inn.params()[0] = -0.0f;  // sign of zero kept
  inn.params()[1] = std::numeric_limits<float>::denorm_min();
  const IkModel model = with_inn(base, inn, "bidirectional");
  const IkModel loaded = round_trip(model);
  expect_same_model(model, loaded);
  EXPECT_TRUE(std::signbit(loaded.inn().params()[0]));
}

TEST(ModelFile, EncodingIsDeterministic) {
  const IkModel model = make_model(4, DensityKind::kConditionalGaussian);
  const std::string bytes = encode_model(model);
  EXPECT_EQ(bytes, encode_model(model));
  EXPECT_EQ(bytes, encode_model(round_trip(model)));
}

// The layout promised in model_format.hpp's comment, seen through the plain
// safetensors reader (what a Python user would see).
TEST(ModelFile, LayoutAndMetadata) {
  const IkModel model = make_model(4, DensityKind::kGaussian);
  const TensorFile file = detail::decode_safetensors(encode_model(model), kPath);
  const auto& meta = file.metadata;
  EXPECT_EQ(meta.at("format"), "innik-model");
  EXPECT_EQ(meta.at("format_version"), "1");
  EXPECT_EQ(meta.at("robot"), model.robot().id());
  EXPECT_EQ(meta.at("dof"), "4");
  EXPECT_EQ(meta.at("pose_dim"), "2");
  EXPECT_EQ(meta.at("density"), "gaussian");
  EXPECT_EQ(meta.at("method"), "expost");
  // The recipe as written, with the typed dataset recipe as its "dataset".
  const nlohmann::json recipe = nlohmann::json::parse(meta.at("recipe"));
  EXPECT_EQ(recipe.at("epochs"), 3);
  EXPECT_EQ(recipe.at("dataset").at("samples"), 1000);
  EXPECT_EQ(recipe.at("dataset").at("seed"), 3);
  EXPECT_EQ(meta.at("summary"), model.provenance().summary_json);
  EXPECT_EQ(meta.at("innik_version"), version());
  const nlohmann::json inn = nlohmann::json::parse(meta.at("inn"));
  EXPECT_EQ(inn.at("dim"), 4);
  EXPECT_EQ(inn.at("blocks"), 3);
  EXPECT_EQ(inn.at("hidden"), 16);
  EXPECT_EQ(inn.at("hidden_layers"), 2);
  EXPECT_EQ(inn.at("clamp"), 1.7);
  EXPECT_EQ(inn.at("seed"), 1);

  // 3 blocks × 2 subnets × 3 layers × (weight, bias), 2 perms, 4 prior, 2
  // density tensors.
  EXPECT_EQ(file.tensors.size(), 3u * 2 * 3 * 2 + 2 + 4 + 2);
  // net1 maps v1 (2) to [s1, t1] (4); weights are [in, out], row-major.
  const DenseLayout& first = model.inn().layout()[1].net1.layers()[0];
  const auto w = detail::read_f32(file, "block1.net1.layer0.weight", {2, 16}, kPath);
  for (int i = 0; i < 2 * 16; ++i) {
    EXPECT_EQ(w[i], model.inn().params()[first.w_offset + i]);
  }
  EXPECT_EQ(file.tensors.at("block2.net2.layer2.weight").shape, (std::vector<std::int64_t>{16, 4}));
  EXPECT_EQ(file.tensors.at("block0.net1.layer1.bias").shape, (std::vector<std::int64_t>{16}));
  const auto perm = detail::read_i64(file, "perm1", {4}, kPath);
  EXPECT_EQ(std::vector<int>(perm.begin(), perm.end()), model.inn().permutations()[1]);
  EXPECT_EQ(file.tensors.count("perm2"), 0u);
  EXPECT_EQ(file.tensors.at("prior.upper").dtype, DType::F64);
  const auto cov = detail::read_f64(file, "density.covariance", {2, 2}, kPath);
  const auto& gaussian = dynamic_cast<const Gaussian&>(model.density());
  EXPECT_EQ(cov[1], gaussian.covariance()(0, 1));
  EXPECT_NE(cov[1], 0.0) << "the test covariance should be non-diagonal";
}

// The seeds of 8 solutions for one target, unrefined (the INN's own output).
Eigen::MatrixXd seeds_of(const IkModel& model) {
  SolveOptions o;
  o.refine_seeds = false;
  o.seed = 3;
  const IkSolver solver(std::make_shared<const IkModel>(model), o);
  const Solutions s = solver.solve(Eigen::Vector3d(0.4, 0.2, 0.5), 8);
  Eigen::MatrixXd seeds(s.size(), model.dof());
  for (int i = 0; i < s.size(); ++i) seeds.row(i) = s.solutions[i].seed.transpose();
  return seeds;
}

TEST(ModelFile, AUrdfModelCarriesItsRobot) {
  const std::shared_ptr<const SpatialChain> chain = panda_position_chain();
  const std::string bytes = encode_model(panda_model(chain));
  const IkModel alone = decode_model(bytes, kPath);
  const IkModel with_robot = decode_model(bytes, kPath, chain);
  EXPECT_EQ(alone.robot().id(), chain->id());
  const auto& rebuilt = dynamic_cast<const SpatialChain&>(alone.robot());
  ASSERT_NE(rebuilt.urdf(), nullptr);
  EXPECT_EQ(rebuilt.urdf()->xml, chain->urdf()->xml);
  EXPECT_EQ(rebuilt.lower_limits(), chain->lower_limits());
  const Eigen::VectorXd theta = Eigen::VectorXd::LinSpaced(7, -0.6, 0.9);
  EXPECT_EQ(rebuilt.forward(theta), chain->forward(theta));
  // The same seeds as with the robot given, and seeds that differ.
  const Eigen::MatrixXd seeds = seeds_of(alone);
  EXPECT_EQ(seeds, seeds_of(with_robot));
  EXPECT_GT((seeds.row(0) - seeds.row(1)).norm(), 1e-3);
  // Written again, the rebuilt model gives the same file.
  EXPECT_EQ(encode_model(alone), bytes);
}

TEST(ModelFile, TheStoredOptionsRebuildTheSameChain) {
  UrdfOptions options;
  options.tip = "panda_link7";  // the base stays the URDF's root
  options.weights = {2.5, 0.25};
  const std::shared_ptr<const SpatialChain> chain = panda_position_chain(options);
  const IkModel loaded = decode_model(encode_model(panda_model(chain)), kPath);
  const auto& rebuilt = dynamic_cast<const SpatialChain&>(loaded.robot());
  EXPECT_EQ(rebuilt.id(),
            "urdf[" + urdf_content_hash(chain->urdf()->xml) + ",panda_link0,panda_link7]:position");
  EXPECT_EQ(rebuilt.task(), PoseTask::kPosition);
  EXPECT_EQ(rebuilt.weights().position, 2.5);
  EXPECT_EQ(rebuilt.weights().rotation, 0.25);
  EXPECT_EQ(rebuilt.urdf()->options.base, "panda_link0");
  EXPECT_EQ(rebuilt.urdf()->options.tip, "panda_link7");
  EXPECT_EQ(rebuilt.tip_transform().matrix(), chain->tip_transform().matrix());
}

TEST(ModelFile, AUrdfModelRefusesAnotherRobot) {
  const std::string bytes = encode_model(panda_model(panda_position_chain()));
  UrdfOptions shorter;
  shorter.tip = "panda_link7";
  UrdfOptions position;
  position.task = PoseTask::kPosition;
  for (const std::shared_ptr<const Robot>& other :
       {std::shared_ptr<const Robot>(
            load_urdf(std::string(INNIK_SOURCE_DIR) + "/robots/iiwa7.urdf", position)),
        std::shared_ptr<const Robot>(load_urdf(innik::testing::kPandaUrdf)),  // the full pose
        std::shared_ptr<const Robot>(panda_position_chain(shorter))}) {
    SCOPED_TRACE(other->id());
    EXPECT_THAT([&] { decode_model(bytes, kPath, other); },
                ::testing::ThrowsMessage<FileError>(HasSubstr("not for the given robot")));
  }
}

TEST(ModelFile, AFileWithoutItsUrdfNeedsItsRobot) {
  // As written before files carried their robot: the same file less the
  // two keys.
  const std::shared_ptr<const SpatialChain> chain = panda_position_chain();
  const IkModel model = panda_model(chain);
  TensorFile file = detail::decode_safetensors(encode_model(model), kPath);
  EXPECT_EQ(file.metadata.erase("urdf"), 1u);
  EXPECT_EQ(file.metadata.erase("urdf_options"), 1u);
  const std::string old = detail::encode_safetensors(file);
  const IkModel loaded = decode_model(old, kPath, chain);
  EXPECT_EQ(loaded.robot().id(), chain->id());
  EXPECT_EQ(seeds_of(loaded), seeds_of(model));
  expect_file_error([&] { decode_model(old, kPath); },
                    {"does not hold its URDF", "--robot", chain->id()});
}

TEST(ModelFile, ChainsWithoutAStorableUrdfAreWrittenWithout) {
  // A chain built in code has no URDF; a URDF that is not UTF-8 cannot go
  // in the JSON header. Both files load with their robot only.
  const std::shared_ptr<const SpatialChain> panda = panda_position_chain();
  auto in_code = std::make_shared<const SpatialChain>(
      panda->joints(), panda->tip_transform(), PoseTask::kPosition, PoseWeights{}, panda->source());
  std::string latin1 = panda->urdf()->xml;
  latin1.insert(latin1.find("<robot"), "<!-- caf\xe9 -->\n");
  UrdfOptions position;
  position.task = PoseTask::kPosition;
  const std::shared_ptr<const SpatialChain> not_utf8 = parse_urdf(latin1, "latin1.urdf", position);
  ASSERT_NE(not_utf8->urdf(), nullptr);
  for (const std::shared_ptr<const SpatialChain>& chain : {in_code, not_utf8}) {
    SCOPED_TRACE(chain->id());
    const std::string bytes = encode_model(panda_model(chain));
    const TensorFile file = detail::decode_safetensors(bytes, kPath);
    EXPECT_EQ(file.metadata.count("urdf"), 0u);
    EXPECT_EQ(file.metadata.count("urdf_options"), 0u);
    EXPECT_EQ(decode_model(bytes, kPath, chain).robot().id(), chain->id());
    expect_file_error([&] { decode_model(bytes, kPath); }, {"does not hold its URDF"});
  }
}

TEST(ModelFile, TheCommittedSpatialModelsCarryTheirRobot) {
  for (const char* name : {"panda-conditional", "panda-expost", "panda-position-conditional",
                           "panda-position-expost"}) {
    SCOPED_TRACE(name);
    const IkModel model = load_model(std::string(INNIK_SOURCE_DIR) + "/models/" + name + ".innik");
    UrdfOptions options;
    if (std::string(name).find("position") != std::string::npos) options.task = PoseTask::kPosition;
    EXPECT_EQ(model.robot().id(), load_urdf(innik::testing::kPandaUrdf, options)->id());
  }
}

TEST(ModelFile, SaveReplacesAnExistingFile) {
  const std::string path = temp_path("replace.innik");
  save_model(path, make_model(4, DensityKind::kStandardNormal));
  const IkModel second = make_model(5, DensityKind::kGaussian);
  save_model(path, second);
  expect_same_model(second, load_model(path));
  std::remove(path.c_str());
}

// ----------------------------------------------------------- copy, validate

// Immutable: no setters and no assignment, so a solver holding a model (or
// any other holder) never sees it change; copies share the immutable robot
// and density.
static_assert(!std::is_copy_assignable_v<IkModel>);
static_assert(!std::is_move_assignable_v<IkModel>);
static_assert(std::is_copy_constructible_v<IkModel>);

TEST(IkModel, CopiesShareTheImmutableParts) {
  const IkModel model = make_model(4, DensityKind::kConditionalGaussian);
  const IkModel copy(model);
  expect_same_model(model, copy);
  EXPECT_EQ(&copy.density(), &model.density());
  EXPECT_EQ(&copy.robot(), &model.robot());
  EXPECT_TRUE(same_bits(copy.inn().params(), model.inn().params()));
}

TEST(IkModel, ConstructorNamesTheInconsistency) {
  const IkModel good = make_model(4, DensityKind::kGaussian);
  const auto density = [&] { return std::shared_ptr<const LatentDensity>(good.density().clone()); };
  const ModelProvenance& provenance = good.provenance();
  expect_invalid([&] { IkModel(nullptr, good.prior(), good.inn(), density(), provenance); },
                 "robot");
  expect_invalid(
      [&] { IkModel(good.shared_robot(), good.prior(), good.inn(), nullptr, provenance); },
      "density");
  expect_invalid(
      [&] {
        IkModel(std::make_shared<PlanarChain>(paper_arm(5)), JointPrior::paper(5), good.inn(),
                density(), provenance);
      },
      "inn: dim 4");
  expect_invalid(
      [&] {
        IkModel(good.shared_robot(), JointPrior::paper(3), good.inn(), density(), provenance);
      },
      "prior");
  expect_invalid(
      [&] {
        IkModel(good.shared_robot(), good.prior(), good.inn(), std::make_shared<StandardNormal>(3),
                provenance);
      },
      "density: dim 3");
  expect_invalid(  // latent size right, pose size wrong
      [&] {
        IkModel(good.shared_robot(), good.prior(), good.inn(),
                std::make_shared<ConditionalGaussian>(3, Eigen::VectorXd::Zero(5),
                                                      Eigen::MatrixXd::Identity(5, 5)),
                provenance);
      },
      "expected 2 pose features");
  expect_invalid(
      [&] {
        IkModel(std::make_shared<PlanarChain>(std::vector<double>{1.0, 1.0}), JointPrior::paper(2),
                Inn<float>(InnConfig{2, 1, 4, 1, 2.0, 0}), std::make_shared<StandardNormal>(1),
                provenance);
      },
      "latent");
  ModelProvenance bad = provenance;
  bad.recipe_json = "{not json";
  expect_invalid([&] { IkModel(good.shared_robot(), good.prior(), good.inn(), density(), bad); },
                 "recipe_json");
  bad = provenance;
  bad.summary_json = "";
  expect_invalid([&] { IkModel(good.shared_robot(), good.prior(), good.inn(), density(), bad); },
                 "summary_json");
}

TEST(IkModel, SaveRefusesModelsItCouldNotLoad) {
  const IkModel good = make_model(4, DensityKind::kGaussian);
  Inn<float> nan_inn = good.inn();
  nan_inn.params()[3] = std::numeric_limits<float>::quiet_NaN();
  const IkModel m = with_inn(good, nan_inn);
  expect_invalid([&] { encode_model(m); }, "parameter 3");
  expect_invalid([&] { save_model(temp_path("never.innik"), m); }, "parameter 3");
  std::ifstream never(temp_path("never.innik"));
  EXPECT_FALSE(never.good()) << "nothing written for an invalid model";
}

TEST(IkModel, TheDatasetRecipeIsTypedAndRoundTrips) {
  const IkModel model = make_model(4, DensityKind::kGaussian);
  const IkModel loaded = decode_model(encode_model(model), kPath);
  ASSERT_TRUE(loaded.provenance().dataset.has_value());
  EXPECT_EQ(loaded.provenance().dataset->samples, 1000);
  EXPECT_EQ(loaded.provenance().dataset->validation, 100);
  EXPECT_EQ(loaded.provenance().dataset->test, 100);
  EXPECT_EQ(loaded.provenance().dataset->seed, 3u);
  // A model trained on data innik did not generate has none, and says so.
  ModelProvenance none = model.provenance();
  none.dataset.reset();
  const IkModel custom =
      model.with_density(std::shared_ptr<const LatentDensity>(model.density().clone()), none);
  EXPECT_FALSE(decode_model(encode_model(custom), kPath).provenance().dataset.has_value());
}

TEST(ModelFile, SaveToUnwritablePathIsFileError) {
  const std::string path = temp_path("no_such_dir/model.innik");
  expect_file_error([&] { save_model(path, make_model(4, DensityKind::kGaussian)); }, {}, path);
}

}  // namespace
}  // namespace innik
