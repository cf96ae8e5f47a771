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

TEST(ModelFile, UrdfModelNeedsItsOwnUrdf) {
  // Position-only Panda: 7 joints, 3-D poses, 4 latent dimensions.
  UrdfOptions options;
  options.task = PoseTask::kPosition;
  const std::string panda = std::string(INNIK_SOURCE_DIR) + "/robots/panda.urdf";
  const std::shared_ptr<const Robot> chain = load_urdf(panda, options);
  const IkModel base = make_model(7, DensityKind::kGaussian);
  const IkModel model(chain, JointPrior::uniform(chain->lower_limits(), chain->upper_limits()),
                      base.inn(), std::make_shared<StandardNormal>(4), base.provenance());
  const std::string bytes = encode_model(model);

  const IkModel loaded = decode_model(bytes, kPath, chain);
  EXPECT_EQ(loaded.robot().id(), chain->id());
  EXPECT_EQ(loaded.prior().kind(), PriorKind::kUniform);
  EXPECT_EQ(loaded.prior().lower(), model.prior().lower());
  EXPECT_EQ(loaded.prior().mean(), model.prior().mean());
  // Without the URDF the id cannot be rebuilt; with another URDF, another
  // task or another tip it is refused.
  EXPECT_THAT([&] { decode_model(bytes, kPath); },
              ::testing::ThrowsMessage<FileError>(::testing::HasSubstr("needs its URDF file")));
  const std::shared_ptr<const Robot> iiwa =
      load_urdf(std::string(INNIK_SOURCE_DIR) + "/robots/iiwa7.urdf", options);
  const std::shared_ptr<const Robot> full = load_urdf(panda);
  options.tip = "panda_link7";
  const std::shared_ptr<const Robot> shorter = load_urdf(panda, options);
  for (const auto& other : {iiwa, full, shorter}) {
    EXPECT_THAT(
        [&] { decode_model(bytes, kPath, other); },
        ::testing::ThrowsMessage<FileError>(::testing::HasSubstr("not for the given robot")));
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
