#include "innik/model/model.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "expect_invalid.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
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
using ::testing::HasSubstr;

constexpr const char* kPath = "models/arm4.innik";
constexpr double kInf = std::numeric_limits<double>::infinity();

// A model whose every part differs from its defaults: random weights (the
// INN is no identity), a prior with and without limits, and a density with
// a non-diagonal covariance fitted to the INN's own latent codes.
IkModel make_model(int dof, DensityKind kind, bool limits = false, std::uint64_t seed = 1) {
  IkModel model;
  model.robot = std::make_shared<PlanarChain>(paper_arm(dof));
  if (limits) {
    Eigen::VectorXd lower = Eigen::VectorXd::Constant(dof, -1.5);
    Eigen::VectorXd upper = Eigen::VectorXd::Constant(dof, 2.0);
    lower[0] = -kInf;  // one-sided and absent limits must survive too
    upper[1] = kInf;
    lower[dof - 1] = -kInf;
    upper[dof - 1] = kInf;
    model.prior = JointPrior(Eigen::VectorXd::Constant(dof, 0.1),
                             Eigen::VectorXd::Constant(dof, 0.7), lower, upper);
  } else {
    model.prior = JointPrior::paper(dof);
  }
  InnConfig config;
  config.dim = dof;
  config.blocks = 3;
  config.hidden = 16;
  config.clamp = 1.7;
  config.seed = seed;
  model.inn = Inn<float>(config);
  Rng rng(seed + 1000);
  for (float& p : model.inn.params()) {
    p = static_cast<float>(0.3 * rng.normal());
    if (p == 0.0f) p = 0.125f;
  }

  const int m = model.robot->pose_dim(), d = dof - m;
  switch (kind) {
    case DensityKind::kStandardNormal:
      model.density = std::make_unique<StandardNormal>(d);
      break;
    case DensityKind::kGaussian:
    case DensityKind::kConditionalGaussian:
    case DensityKind::kGaussianMixture:
    case DensityKind::kConditionalGaussianMixture: {
      RowMatrixXd theta(64, dof);
      for (int i = 0; i < theta.rows(); ++i) model.prior.sample(rng, theta.row(i).data());
      RowMat<float> out(theta.rows(), dof);
      Inn<float>::Workspace ws;
      model.inn.forward(theta.cast<float>(), out, ws);
      const RowMatrixXd z = out.rightCols(d).cast<double>();
      if (kind == DensityKind::kGaussian) {
        model.density = std::make_unique<Gaussian>(Gaussian::fit(z));
      } else if (kind == DensityKind::kGaussianMixture) {
        model.density = std::make_unique<GaussianMixture>(GaussianMixture::fit(z, 3));
      } else if (kind == DensityKind::kConditionalGaussianMixture) {
        model.density = std::make_unique<ConditionalGaussianMixture>(
            ConditionalGaussianMixture::fit(model.robot->forward_batch(theta), z, 2));
      } else {
        model.density = std::make_unique<ConditionalGaussian>(
            ConditionalGaussian::fit(model.robot->forward_batch(theta), z));
      }
      break;
    }
  }
  model.method = "expost";
  model.recipe_json = R"({"epochs": 3, "lr": 0.001, "dataset": {"n": 1000}})";
  model.summary_json = R"({"history": [{"epoch": 1, "loss": 0.5}]})";
  return model;
}

// Bit-for-bit equality of two float arrays (NaN-safe, -0 != +0).
bool same_bits(const Vec<float>& a, const Vec<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(float) * a.size()) == 0;
}

void expect_same_density(const LatentDensity& a, const LatentDensity& b) {
  ASSERT_EQ(a.kind(), b.kind());
  EXPECT_EQ(a.dim(), b.dim());
  EXPECT_EQ(a.pose_dim(), b.pose_dim());
  if (a.kind() == DensityKind::kGaussian) {
    const auto& ga = dynamic_cast<const Gaussian&>(a);
    const auto& gb = dynamic_cast<const Gaussian&>(b);
    EXPECT_EQ(ga.mean(), gb.mean());
    EXPECT_EQ(ga.covariance(), gb.covariance());
  } else if (a.kind() == DensityKind::kConditionalGaussian) {
    const auto& ca = dynamic_cast<const ConditionalGaussian&>(a);
    const auto& cb = dynamic_cast<const ConditionalGaussian&>(b);
    EXPECT_EQ(ca.joint_mean(), cb.joint_mean());
    EXPECT_EQ(ca.joint_covariance(), cb.joint_covariance());
  } else if (a.kind() == DensityKind::kGaussianMixture) {
    const auto& ma = dynamic_cast<const GaussianMixture&>(a);
    const auto& mb = dynamic_cast<const GaussianMixture&>(b);
    ASSERT_EQ(ma.components(), mb.components());
    EXPECT_EQ(ma.weights(), mb.weights());
    for (int c = 0; c < ma.components(); ++c) {
      EXPECT_EQ(ma.component(c).mean(), mb.component(c).mean());
      EXPECT_EQ(ma.component(c).covariance(), mb.component(c).covariance());
    }
  } else if (a.kind() == DensityKind::kConditionalGaussianMixture) {
    const auto& ma = dynamic_cast<const ConditionalGaussianMixture&>(a);
    const auto& mb = dynamic_cast<const ConditionalGaussianMixture&>(b);
    ASSERT_EQ(ma.components(), mb.components());
    EXPECT_EQ(ma.weights(), mb.weights());
    for (int c = 0; c < ma.components(); ++c) {
      EXPECT_EQ(ma.component(c).joint_mean(), mb.component(c).joint_mean());
      EXPECT_EQ(ma.component(c).joint_covariance(), mb.component(c).joint_covariance());
    }
  }
  // Same parameters must also mean the same draws.
  Rng ra(7), rb(7);
  const Eigen::VectorXd pose = Eigen::VectorXd::Constant(a.pose_dim(), 0.4);
  EXPECT_EQ(a.sample(ra, 5, pose), b.sample(rb, 5, pose));
}

void expect_same_model(const IkModel& a, const IkModel& b) {
  ASSERT_TRUE(a.robot && b.robot);
  EXPECT_EQ(a.robot->id(), b.robot->id());
  EXPECT_EQ(a.dof(), b.dof());
  EXPECT_EQ(a.pose_dim(), b.pose_dim());

  const InnConfig& ca = a.inn.config();
  const InnConfig& cb = b.inn.config();
  EXPECT_EQ(ca.dim, cb.dim);
  EXPECT_EQ(ca.blocks, cb.blocks);
  EXPECT_EQ(ca.hidden, cb.hidden);
  EXPECT_EQ(ca.hidden_layers, cb.hidden_layers);
  EXPECT_EQ(ca.clamp, cb.clamp);
  EXPECT_EQ(ca.seed, cb.seed);
  EXPECT_TRUE(same_bits(a.inn.params(), b.inn.params()));
  EXPECT_EQ(a.inn.permutations(), b.inn.permutations());

  EXPECT_EQ(a.prior.mean(), b.prior.mean());
  EXPECT_EQ(a.prior.std(), b.prior.std());
  EXPECT_EQ(a.prior.lower(), b.prior.lower());
  EXPECT_EQ(a.prior.upper(), b.prior.upper());
  EXPECT_EQ(a.prior.has_limits(), b.prior.has_limits());

  ASSERT_TRUE(a.density && b.density);
  expect_same_density(*a.density, *b.density);
  EXPECT_EQ(a.method, b.method);
  EXPECT_EQ(a.recipe_json, b.recipe_json);
  EXPECT_EQ(a.summary_json, b.summary_json);

  // The networks compute the same functions in both directions.
  Rng rng(99);
  const int n = a.dof();
  RowMat<float> in(23, n);
  for (Eigen::Index i = 0; i < in.size(); ++i) {
    in.data()[i] = static_cast<float>(rng.normal());
  }
  RowMat<float> fa(23, n), fb(23, n), ia(23, n), ib(23, n);
  Inn<float>::Workspace wa, wb;
  a.inn.forward(in, fa, wa);
  b.inn.forward(in, fb, wb);
  a.inn.inverse(in, ia, wa);
  b.inn.inverse(in, ib, wb);
  EXPECT_EQ(fa, fb);
  EXPECT_EQ(ia, ib);
  EXPECT_GT((fa - in).cwiseAbs().maxCoeff(), 1e-3f) << "the INN is the identity";
}

IkModel round_trip(const IkModel& model) { return decode_model(encode_model(model), kPath); }

// Throws unless `call` throws a FileError whose message names kPath and
// contains every word in `words`.
template <typename Call>
void expect_file_error(Call call, const std::vector<std::string>& words,
                       const std::string& path = kPath) {
  try {
    call();
    ADD_FAILURE() << "no FileError thrown";
  } catch (const FileError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
    EXPECT_EQ(e.path(), path);
    for (const std::string& word : words) EXPECT_THAT(e.what(), HasSubstr(word));
  }
}

// Decodes a model file, lets `edit` change the container, re-encodes it and
// expects decode_model to refuse it with `words` in the message.
template <typename Edit>
void expect_refused_after(const IkModel& model, Edit edit, const std::vector<std::string>& words) {
  TensorFile file = detail::decode_safetensors(encode_model(model), kPath);
  edit(file);
  const std::string bytes = detail::encode_safetensors(file);
  expect_file_error([&] { decode_model(bytes, kPath); }, words);
}

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "innik_model_test_" + name;
}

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
  ASSERT_TRUE(model.prior.has_limits());
  const IkModel loaded = round_trip(model);
  expect_same_model(model, loaded);
  EXPECT_EQ(loaded.prior.lower()[0], -kInf);
  EXPECT_EQ(loaded.prior.upper()[1], kInf);
  EXPECT_EQ(loaded.prior.lower()[1], -1.5);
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
    const Eigen::VectorXd pose = model.density->conditional()
                                     ? Eigen::VectorXd(Eigen::Vector2d(0.9, -0.4))
                                     : Eigen::VectorXd();
    Rng ra(11), rb(11);
    const RowMatrixXd a = model.density->sample(ra, 500, pose);
    const RowMatrixXd b = loaded.density->sample(rb, 500, pose);
    ASSERT_EQ(a.rows(), 500);
    EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(double) * a.size()), 0);
    for (int i = 0; i < 5; ++i) {
      EXPECT_EQ(model.density->log_prob(a.row(i).data(), pose.data()),
                loaded.density->log_prob(a.row(i).data(), pose.data()));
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
  IkModel model = make_model(6, DensityKind::kGaussian);
  InnConfig config = model.inn.config();
  config.blocks = 1;  // no permutations at all
  config.hidden_layers = 0;
  config.seed = std::numeric_limits<std::uint64_t>::max();
  model.inn = Inn<float>(config);
  Rng rng(5);
  for (float& p : model.inn.params()) p = static_cast<float>(rng.normal());
  model.inn.params()[0] = -0.0f;  // sign of zero kept
  model.inn.params()[1] = std::numeric_limits<float>::denorm_min();
  model.method = "bidirectional";
  const IkModel loaded = round_trip(model);
  expect_same_model(model, loaded);
  EXPECT_TRUE(std::signbit(loaded.inn.params()[0]));
}

TEST(ModelFile, EncodingIsDeterministic) {
  const IkModel model = make_model(4, DensityKind::kConditionalGaussian);
  const std::string bytes = encode_model(model);
  EXPECT_EQ(bytes, encode_model(model));
  EXPECT_EQ(bytes, encode_model(round_trip(model)));
}

// The layout promised in model.cpp's comment, seen through the plain
// safetensors reader (what a Python user would see).
TEST(ModelFile, LayoutAndMetadata) {
  const IkModel model = make_model(4, DensityKind::kGaussian);
  const TensorFile file = detail::decode_safetensors(encode_model(model), kPath);
  const auto& meta = file.metadata;
  EXPECT_EQ(meta.at("format"), "innik-model");
  EXPECT_EQ(meta.at("format_version"), "1");
  EXPECT_EQ(meta.at("robot"), model.robot->id());
  EXPECT_EQ(meta.at("dof"), "4");
  EXPECT_EQ(meta.at("pose_dim"), "2");
  EXPECT_EQ(meta.at("density"), "gaussian");
  EXPECT_EQ(meta.at("method"), "expost");
  EXPECT_EQ(meta.at("recipe"), model.recipe_json);
  EXPECT_EQ(meta.at("summary"), model.summary_json);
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
  const DenseLayout& first = model.inn.layout()[1].net1.layers()[0];
  const auto w = detail::read_f32(file, "block1.net1.layer0.weight", {2, 16}, kPath);
  for (int i = 0; i < 2 * 16; ++i) {
    EXPECT_EQ(w[i], model.inn.params()[first.w_offset + i]);
  }
  EXPECT_EQ(file.tensors.at("block2.net2.layer2.weight").shape, (std::vector<std::int64_t>{16, 4}));
  EXPECT_EQ(file.tensors.at("block0.net1.layer1.bias").shape, (std::vector<std::int64_t>{16}));
  const auto perm = detail::read_i64(file, "perm1", {4}, kPath);
  EXPECT_EQ(std::vector<int>(perm.begin(), perm.end()), model.inn.permutations()[1]);
  EXPECT_EQ(file.tensors.count("perm2"), 0u);
  EXPECT_EQ(file.tensors.at("prior.upper").dtype, DType::F64);
  const auto cov = detail::read_f64(file, "density.covariance", {2, 2}, kPath);
  const auto& gaussian = dynamic_cast<const Gaussian&>(*model.density);
  EXPECT_EQ(cov[1], gaussian.covariance()(0, 1));
  EXPECT_NE(cov[1], 0.0) << "the test covariance should be non-diagonal";
}

TEST(ModelFile, UrdfModelNeedsItsOwnUrdf) {
  // Position-only Panda: 7 joints, 3-D poses, 4 latent dimensions.
  UrdfOptions options;
  options.task = PoseTask::kPosition;
  const std::string panda = std::string(INNIK_SOURCE_DIR) + "/robots/panda.urdf";
  const std::shared_ptr<const Robot> chain = load_urdf(panda, options);
  IkModel model = make_model(7, DensityKind::kGaussian);
  model.robot = chain;
  model.density = std::make_unique<StandardNormal>(4);
  model.prior = JointPrior::uniform(chain->lower_limits(), chain->upper_limits());
  const std::string bytes = encode_model(model);

  const IkModel loaded = decode_model(bytes, kPath, chain);
  EXPECT_EQ(loaded.robot->id(), chain->id());
  EXPECT_EQ(loaded.prior.kind(), PriorKind::kUniform);
  EXPECT_EQ(loaded.prior.lower(), model.prior.lower());
  EXPECT_EQ(loaded.prior.mean(), model.prior.mean());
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

TEST(IkModel, CopyIsDeep) {
  const IkModel model = make_model(4, DensityKind::kConditionalGaussian);
  IkModel copy(model);
  expect_same_model(model, copy);
  EXPECT_NE(copy.density.get(), model.density.get());
  copy.inn.params()[0] += 1.0f;
  EXPECT_NE(copy.inn.params()[0], model.inn.params()[0]);

  IkModel assigned = make_model(5, DensityKind::kStandardNormal);
  assigned = model;
  expect_same_model(model, assigned);
  EXPECT_NE(assigned.density.get(), model.density.get());
  const IkModel& self = assigned;
  assigned = self;  // self-assignment keeps the model intact
  expect_same_model(model, assigned);

  IkModel empty;
  empty.density.reset();
  IkModel empty_copy(empty);
  EXPECT_EQ(empty_copy.density, nullptr);
}

using innik::testing::expect_invalid;

TEST(IkModel, ValidateNamesTheInconsistency) {
  const IkModel good = make_model(4, DensityKind::kGaussian);
  EXPECT_NO_THROW(good.validate());

  IkModel m = good;
  m.robot.reset();
  expect_invalid([&] { m.validate(); }, "robot");

  m = good;
  m.density.reset();
  expect_invalid([&] { m.validate(); }, "density");

  m = good;
  m.robot = std::make_shared<PlanarChain>(paper_arm(5));
  expect_invalid([&] { m.validate(); }, "inn: dim 4");

  m = good;
  m.prior = JointPrior::paper(3);
  expect_invalid([&] { m.validate(); }, "prior");

  m = good;
  m.density = std::make_unique<StandardNormal>(3);
  expect_invalid([&] { m.validate(); }, "density: dim 3");

  m = good;  // latent size right, pose size wrong
  m.density = std::make_unique<ConditionalGaussian>(3, Eigen::VectorXd::Zero(5),
                                                    Eigen::MatrixXd::Identity(5, 5));
  expect_invalid([&] { m.validate(); }, "pose_dim");

  m = good;
  m.robot = std::make_shared<PlanarChain>(std::vector<double>{1.0, 1.0});
  m.inn = Inn<float>(InnConfig{2, 1, 4, 1, 2.0, 0});
  m.prior = JointPrior::paper(2);
  expect_invalid([&] { m.validate(); }, "latent");
}

TEST(IkModel, SaveRefusesModelsItCouldNotLoad) {
  const IkModel good = make_model(4, DensityKind::kGaussian);
  IkModel m = good;
  m.density.reset();
  expect_invalid([&] { encode_model(m); }, "density");
  expect_invalid([&] { save_model(temp_path("never.innik"), m); }, "density");
  std::ifstream never(temp_path("never.innik"));
  EXPECT_FALSE(never.good()) << "nothing written for an invalid model";

  m = good;
  m.inn.params()[3] = std::numeric_limits<float>::quiet_NaN();
  expect_invalid([&] { encode_model(m); }, "parameter 3");

  m = good;
  m.recipe_json = "{not json";
  expect_invalid([&] { encode_model(m); }, "recipe_json");
  m = good;
  m.summary_json = "";
  expect_invalid([&] { encode_model(m); }, "summary_json");
}

TEST(ModelFile, SaveToUnwritablePathIsFileError) {
  const std::string path = temp_path("no_such_dir/model.innik");
  expect_file_error([&] { save_model(path, make_model(4, DensityKind::kGaussian)); }, {}, path);
}

// ------------------------------------------------------------ bad files

TEST(ModelFile, MissingFileAndDirectory) {
  const std::string missing = temp_path("does_not_exist.innik");
  expect_file_error([&] { load_model(missing); }, {"cannot open"}, missing);
  const std::string dir = ::testing::TempDir();
  expect_file_error([&] { load_model(dir); }, {"directory"}, dir);
}

TEST(ModelFile, EmptyFileAndGarbage) {
  const std::string path = temp_path("empty.innik");
  { std::ofstream(path, std::ios::binary | std::ios::trunc); }
  expect_file_error([&] { load_model(path); }, {"too short"}, path);
  std::remove(path.c_str());

  expect_file_error([] { decode_model("", kPath); }, {"too short"});
  Rng rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    std::string garbage(8 + rng.uniform_int(200), '\0');
    for (char& c : garbage) c = static_cast<char>(rng.uniform_int(256));
    if (trial % 2 == 0) {  // a plausible length prefix, garbage header
      for (int i = 0; i < 8; ++i) garbage[i] = 0;
      garbage[0] = static_cast<char>(garbage.size() - 8);
    }
    expect_file_error([&] { decode_model(garbage, kPath); }, {});
  }
}

TEST(ModelFile, SafetensorsFileThatIsNoModel) {
  TensorFile file;
  const std::vector<float> w = {1, 2, 3, 4};
  file.tensors["weight"] = detail::make_tensor(w.data(), {2, 2});
  expect_file_error([&] { decode_model(detail::encode_safetensors(file), kPath); },
                    {"not an innik model", "format"});
  file.metadata["format"] = "pytorch";
  expect_file_error([&] { decode_model(detail::encode_safetensors(file), kPath); },
                    {"not an innik model", "pytorch"});
}

TEST(ModelFile, FormatVersion) {
  const IkModel model = make_model(4, DensityKind::kGaussian);
  expect_refused_after(model, [](TensorFile& f) { f.metadata["format_version"] = "2"; },
                       {"newer innik", "format version 2", "reads up to 1"});
  expect_refused_after(
      model, [](TensorFile& f) { f.metadata["format_version"] = "99999999999999999999999"; },
      {"newer innik"});
  for (const char* bad : {"", "1.0", "-1", " 1", "one"}) {
    SCOPED_TRACE(bad);
    expect_refused_after(model, [&](TensorFile& f) { f.metadata["format_version"] = bad; },
                         {"format_version", "not an integer"});
  }
  expect_refused_after(model, [](TensorFile& f) { f.metadata["format_version"] = "0"; },
                       {"format_version", "invalid"});
  expect_refused_after(model, [](TensorFile& f) { f.metadata.erase("format_version"); },
                       {"format_version", "missing"});
}

TEST(ModelFile, BadMetadata) {
  const IkModel model = make_model(4, DensityKind::kGaussian);
  for (const char* key : {"robot", "dof", "pose_dim", "inn", "density", "method", "recipe",
                          "summary", "innik_version"}) {
    SCOPED_TRACE(key);
    expect_refused_after(model, [&](TensorFile& f) { f.metadata.erase(key); },
                         {std::string("\"") + key + "\" is missing"});
  }
  auto set = [](const char* key, std::string value) {
    return [=](TensorFile& f) { f.metadata[key] = value; };
  };
  expect_refused_after(model, set("robot", "scara[1,2]"), {"robot", "unknown"});
  expect_refused_after(model, set("robot", "planar[0.5,-1,1]"), {"robot"});
  expect_refused_after(model, set("robot", "planar[1,1]"), {"dof", "4", "2"});
  expect_refused_after(model, set("dof", "5"), {"dof", "5"});
  expect_refused_after(model, set("dof", "four"), {"dof", "not an integer"});
  expect_refused_after(model, set("pose_dim", "3"), {"pose_dim"});
  expect_refused_after(model, set("density", "mixture"), {"density", "mixture"});
  expect_refused_after(model, set("recipe", "{\"a\": "), {"recipe", "JSON"});
  expect_refused_after(model, set("summary", std::string(100000, '[')), {"summary", "JSON"});
}

TEST(ModelFile, BadInnConfig) {
  const IkModel model = make_model(4, DensityKind::kGaussian);
  const std::string good = R"("dim":4,"blocks":3,"hidden":16,"hidden_layers":2,"clamp":1.7)";
  auto inn = [](std::string value) { return [=](TensorFile& f) { f.metadata["inn"] = value; }; };
  expect_refused_after(model, inn("{"), {"inn", "not valid JSON"});
  expect_refused_after(model, inn("[4, 3]"), {"inn", "not a JSON object"});
  expect_refused_after(model, inn("{" + good + "}"), {"inn", "missing \"seed\""});
  expect_refused_after(model, inn("{" + good + ",\"seed\":1,\"x\":1}"), {"inn", "unknown key"});
  expect_refused_after(model, inn("{" + good + ",\"seed\":-1}"), {"inn", "seed"});
  expect_refused_after(
      model, inn(R"({"dim":4,"blocks":0,"hidden":16,"hidden_layers":2,"clamp":1.7,"seed":1})"),
      {"inn", "blocks"});
  expect_refused_after(
      model, inn(R"({"dim":4,"blocks":3,"hidden":16,"hidden_layers":2,"clamp":"big","seed":1})"),
      {"inn", "clamp"});
  expect_refused_after(
      model, inn(R"({"dim":4,"blocks":3.5,"hidden":16,"hidden_layers":2,"clamp":1,"seed":1})"),
      {"inn", "blocks"});
  expect_refused_after(
      model,
      inn(R"({"dim":4,"blocks":3,"hidden":4294967312,"hidden_layers":2,"clamp":1,"seed":1})"),
      {"inn", "hidden"});
  expect_refused_after(
      model, inn(R"({"dim":5,"blocks":3,"hidden":16,"hidden_layers":2,"clamp":1.7,"seed":1})"),
      {"inn", "dim 5", "dof 4"});
  // A config that would need far more weights than the file holds is
  // refused before anything of that size is allocated.
  expect_refused_after(
      model, inn(R"({"dim":4,"blocks":64,"hidden":8192,"hidden_layers":16,"clamp":1.7,"seed":1})"),
      {"block0.net1.layer0.weight", "shape"});
}

TEST(ModelFile, BadTensors) {
  const IkModel model = make_model(4, DensityKind::kGaussian);
  expect_refused_after(model, [](TensorFile& f) { f.tensors.erase("block1.net2.layer1.bias"); },
                       {"\"block1.net2.layer1.bias\"", "missing"});
  expect_refused_after(model, [](TensorFile& f) { f.tensors.erase("density.covariance"); },
                       {"density.covariance", "missing"});
  expect_refused_after(model, [](TensorFile& f) { f.tensors.erase("perm0"); },
                       {"perm0", "missing"});
  expect_refused_after(model,
                       [](TensorFile& f) { f.tensors["extra"] = f.tensors.at("prior.mean"); },
                       {"unexpected tensor", "extra"});
  expect_refused_after(model, [](TensorFile& f) { f.tensors["perm2"] = f.tensors.at("perm1"); },
                       {"unexpected tensor", "perm2"});
  expect_refused_after(model,
                       [](TensorFile& f) {
                         const std::vector<double> v(5, 0.0);
                         f.tensors["prior.mean"] = detail::make_tensor(v.data(), {5});
                       },
                       {"prior.mean", "shape [5]", "expected [4]"});
  expect_refused_after(
      model,
      [](TensorFile& f) {
        const std::vector<float> v(2 * 16, 0.0f);
        f.tensors["block0.net1.layer0.weight"] = detail::make_tensor(v.data(), {16, 2});
      },
      {"block0.net1.layer0.weight", "shape"});
  expect_refused_after(model,
                       [](TensorFile& f) {
                         const std::vector<float> v(4, 0.0f);
                         f.tensors["prior.std"] = detail::make_tensor(v.data(), {4});
                       },
                       {"prior.std", "dtype F32"});
}

TEST(ModelFile, BadValues) {
  const IkModel model = make_model(4, DensityKind::kGaussian);
  auto set_f32 = [](const char* name, int index, float value) {
    return [=](TensorFile& f) {
      std::memcpy(&f.tensors.at(name).bytes[sizeof(float) * index], &value, sizeof value);
    };
  };
  auto set_f64 = [](const char* name, int index, double value) {
    return [=](TensorFile& f) {
      std::memcpy(&f.tensors.at(name).bytes[sizeof(double) * index], &value, sizeof value);
    };
  };
  auto set_perm = [](std::vector<std::int64_t> perm) {
    return [=](TensorFile& f) { f.tensors["perm0"] = detail::make_tensor(perm.data(), {4}); };
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  expect_refused_after(model, set_f32("block2.net1.layer1.weight", 17, nan),
                       {"block2.net1.layer1.weight", "NaN"});
  expect_refused_after(model, set_f32("block0.net2.layer2.bias", 1, INFINITY),
                       {"block0.net2.layer2.bias", "infinity"});
  expect_refused_after(model, set_perm({0, 0, 1, 2}), {"perm0", "not a permutation"});
  expect_refused_after(model, set_perm({0, 1, 2, 4}), {"perm0", "not a permutation"});
  expect_refused_after(model, set_perm({0, 1, 2, -3}), {"perm0", "not a permutation"});
  // Would read as 3 if narrowed to 32 bits before the check.
  expect_refused_after(model, set_perm({0, 1, 2, (std::int64_t{1} << 32) + 3}),
                       {"perm0", "not a permutation"});
  // Not positive definite: eigenvalues 3 and -1.
  expect_refused_after(model,
                       [](TensorFile& f) {
                         const std::vector<double> cov = {1, 2, 2, 1};
                         f.tensors["density.covariance"] = detail::make_tensor(cov.data(), {2, 2});
                       },
                       {"density", "covariance"});
  expect_refused_after(model, set_f64("density.covariance", 1, 0.25),
                       {"density", "covariance"});  // no longer symmetric
  expect_refused_after(model, set_f64("density.mean", 0, kInf), {"density.mean"});
  expect_refused_after(model, set_f64("prior.std", 2, -0.5), {"prior", "std[2]"});
  expect_refused_after(model, set_f64("prior.mean", 0, kInf), {"prior.mean"});
  expect_refused_after(model, set_f64("prior.lower", 1, std::nan("")), {"prior.lower", "NaN"});
  expect_refused_after(model,
                       [&](TensorFile& f) {
                         set_f64("prior.lower", 3, 1.0)(f);
                         set_f64("prior.upper", 3, 0.5)(f);
                       },
                       {"prior", "lower[3]"});
  expect_refused_after(make_model(4, DensityKind::kConditionalGaussian),
                       set_f64("density.joint_covariance", 0, -1.0),
                       {"density", "joint_covariance"});
}

TEST(ModelFile, RefusesBadMixtures) {
  const IkModel gmm = make_model(4, DensityKind::kGaussianMixture);  // K = 3, d = 2
  auto set_f64 = [](const std::string& name, std::size_t index, double value) {
    return [=](TensorFile& f) {
      std::memcpy(&f.tensors.at(name).bytes[sizeof(double) * index], &value, sizeof value);
    };
  };
  expect_refused_after(gmm, set_f64("density.weights", 0, 0.9), {"weights", "sum to 1"});
  expect_refused_after(gmm, set_f64("density.weights", 1, -0.1), {"weights", "entry 1"});
  expect_refused_after(gmm, set_f64("density.weights", 2, std::nan("")),
                       {"density.weights", "NaN"});
  expect_refused_after(gmm, set_f64("density.means", 3, kInf), {"density.means"});
  // Component 1's covariance [[1, 2], [2, 1]]: eigenvalues 3 and -1.
  expect_refused_after(gmm,
                       [&](TensorFile& f) {
                         for (const auto& [i, v] :
                              std::vector<std::pair<int, double>>{{4, 1}, {5, 2}, {6, 2}, {7, 1}}) {
                           set_f64("density.covariances", i, v)(f);
                         }
                       },
                       {"covariances", "component 1", "positive definite"});
  expect_refused_after(gmm, set_f64("density.covariances", 1, 0.123),
                       {"covariances", "component 0", "symmetric"});
  expect_refused_after(gmm, [](TensorFile& f) { f.tensors.erase("density.weights"); },
                       {"density.weights", "missing"});
  expect_refused_after(gmm,
                       [](TensorFile& f) {
                         const std::vector<double> w = {0.5, 0.5};
                         f.tensors["density.weights"] = detail::make_tensor(w.data(), {2});
                       },
                       {"density.means", "shape"});  // K = 2 but 3 means
  expect_refused_after(gmm,
                       [](TensorFile& f) {
                         const std::vector<double> w(65, 1.0 / 65);
                         f.tensors["density.weights"] = detail::make_tensor(w.data(), {65});
                       },
                       {"density.weights", "1 <= K <= 64"});
  const IkModel conditional = make_model(4, DensityKind::kConditionalGaussianMixture);
  expect_refused_after(conditional, set_f64("density.joint_covariances", 16 + 0, -1.0),
                       {"joint_covariances", "component 1"});
  expect_refused_after(conditional, [](TensorFile& f) { f.tensors.erase("density.joint_means"); },
                       {"density.joint_means", "missing"});
}

// ------------------------------------------------------ robustness sweeps

// A model small enough that sweeping every byte stays fast.
IkModel small_model() {
  IkModel model = make_model(4, DensityKind::kGaussian, /*limits=*/true);
  InnConfig config = model.inn.config();
  config.blocks = 2;
  config.hidden = 3;
  config.hidden_layers = 1;
  model.inn = Inn<float>(config);
  Rng rng(11);
  for (float& p : model.inn.params()) p = static_cast<float>(0.5 * rng.normal());
  return model;
}

TEST(ModelFile, EveryTruncationIsRefused) {
  const std::string bytes = encode_model(small_model());
  ASSERT_NO_THROW(decode_model(bytes, kPath));
  for (std::size_t length = 0; length < bytes.size(); ++length) {
    try {
      decode_model(std::string_view(bytes).substr(0, length), kPath);
      ADD_FAILURE() << "truncation to " << length << " bytes was accepted";
    } catch (const FileError& e) {
      if (std::string(e.what()).find(kPath) == std::string::npos) {
        ADD_FAILURE() << "message without the path: " << e.what();
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << "length " << length << ": not a FileError: " << e.what();
    }
  }
}

// Every single-bit flip either still loads a valid model or is refused
// with a FileError; nothing crashes and nothing else escapes.
TEST(ModelFile, EverySingleBitFlipLoadsOrIsRefused) {
  const std::string bytes = encode_model(small_model());
  int loaded = 0, refused = 0;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      std::string flipped = bytes;
      flipped[i] = static_cast<char>(flipped[i] ^ (1 << bit));
      try {
        const IkModel model = decode_model(flipped, kPath);
        model.validate();
        // What loads must save again.
        decode_model(encode_model(model), kPath);
        ++loaded;
      } catch (const FileError&) {
        ++refused;
      } catch (const std::exception& e) {
        ADD_FAILURE() << "byte " << i << " bit " << bit << ": " << e.what();
      }
    }
  }
  // Flips in the weights load, flips in the structure do not.
  EXPECT_GT(loaded, 0);
  EXPECT_GT(refused, 0);
}

}  // namespace
}  // namespace innik
