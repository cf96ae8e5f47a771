// Models for the model-file tests (tests/model/): one whose every part
// differs from its defaults, and checks that two models are the same bit for
// bit or that a file is refused with a FileError naming the problem.
#pragma once

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/safetensors.hpp"
#include "innik/core/file_error.hpp"
#include "innik/density/gaussian_mixture.hpp"
#include "innik/model/model.hpp"
#include "innik/robot/urdf.hpp"

namespace innik::testing {

inline constexpr const char* kPath = "models/arm4.innik";
inline constexpr double kInf = std::numeric_limits<double>::infinity();

// A model whose every part differs from its defaults: random weights (the
// INN is no identity), a prior with and without limits, and a density with
// a non-diagonal covariance fitted to the INN's own latent codes.
inline IkModel make_model(int dof, DensityKind kind, bool limits = false, std::uint64_t seed = 1) {
  auto robot = std::make_shared<PlanarChain>(paper_arm(dof));
  JointPrior prior = JointPrior::paper(dof);
  if (limits) {
    Eigen::VectorXd lower = Eigen::VectorXd::Constant(dof, -1.5);
    Eigen::VectorXd upper = Eigen::VectorXd::Constant(dof, 2.0);
    lower[0] = -kInf;  // one-sided and absent limits must survive too
    upper[1] = kInf;
    lower[dof - 1] = -kInf;
    upper[dof - 1] = kInf;
    prior = JointPrior(Eigen::VectorXd::Constant(dof, 0.1), Eigen::VectorXd::Constant(dof, 0.7),
                       lower, upper);
  }
  InnConfig config;
  config.dim = dof;
  config.blocks = 3;
  config.hidden = 16;
  config.clamp = 1.7;
  config.seed = seed;
  Inn<float> inn(config);
  Rng rng(seed + 1000);
  for (float& p : inn.params()) {
    p = static_cast<float>(0.3 * rng.normal());
    if (p == 0.0f) p = 0.125f;
  }

  const int m = robot->pose_dim(), d = dof - m;
  std::shared_ptr<const LatentDensity> density;
  switch (kind) {
    case DensityKind::kStandardNormal:
      density = std::make_unique<StandardNormal>(d);
      break;
    case DensityKind::kGaussian:
    case DensityKind::kConditionalGaussian:
    case DensityKind::kGaussianMixture:
    case DensityKind::kConditionalGaussianMixture: {
      RowMatrixXd theta(64, dof);
      for (int i = 0; i < theta.rows(); ++i) prior.sample(rng, theta.row(i).data());
      RowMat<float> out(theta.rows(), dof);
      Inn<float>::Workspace ws;
      inn.forward(theta.cast<float>(), out, ws);
      const RowMatrixXd z = out.rightCols(d).cast<double>();
      if (kind == DensityKind::kGaussian) {
        density = std::make_unique<Gaussian>(Gaussian::fit(z));
      } else if (kind == DensityKind::kGaussianMixture) {
        density = std::make_unique<GaussianMixture>(GaussianMixture::fit(z, 3));
      } else if (kind == DensityKind::kConditionalGaussianMixture) {
        density = std::make_unique<ConditionalGaussianMixture>(
            ConditionalGaussianMixture::fit(robot->forward_batch(theta), z, 2));
      } else {
        density = std::make_unique<ConditionalGaussian>(
            ConditionalGaussian::fit(robot->forward_batch(theta), z));
      }
      break;
    }
  }
  ModelProvenance provenance;
  provenance.method = "expost";
  provenance.dataset = DatasetRecipe{1000, 100, 100, 3};
  provenance.recipe_json = R"({"epochs": 3, "lr": 0.001})";
  provenance.summary_json = R"({"history": [{"epoch": 1, "loss": 0.5}]})";
  return IkModel(robot, prior, inn, density, provenance);
}

inline const std::string kPandaUrdf = std::string(INNIK_SOURCE_DIR) + "/robots/panda.urdf";

// Panda's chain for its position (7 joints, 3-D poses: an ex-post model has
// 4 latents), loaded from its URDF unless `options` says otherwise.
inline std::shared_ptr<const SpatialChain> panda_position_chain(UrdfOptions options = {}) {
  options.task = PoseTask::kPosition;
  return load_urdf(kPandaUrdf, options);
}

// An ex-post model of `chain` (7 joints, position task): make_model's
// network, a uniform prior within the limits, N(0, I) latents.
inline IkModel panda_model(const std::shared_ptr<const Robot>& chain) {
  const IkModel base = make_model(7, DensityKind::kGaussian);
  return IkModel(chain, JointPrior::uniform(chain->lower_limits(), chain->upper_limits()),
                 base.inn(), std::make_shared<StandardNormal>(4), base.provenance());
}

// The same model with another network (same dof) and, optionally, method.
inline IkModel with_inn(const IkModel& model, Inn<float> inn, const std::string& method = "") {
  ModelProvenance provenance = model.provenance();
  if (!method.empty()) provenance.method = method;
  return IkModel(model.shared_robot(), model.prior(), std::move(inn),
                 std::shared_ptr<const LatentDensity>(model.density().clone()), provenance);
}

// Bit-for-bit equality of two float arrays (NaN-safe, -0 != +0).
inline bool same_bits(const Vec<float>& a, const Vec<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(float) * a.size()) == 0;
}

inline void expect_same_density(const LatentDensity& a, const LatentDensity& b) {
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

inline void expect_same_model(const IkModel& a, const IkModel& b) {
  EXPECT_EQ(a.robot().id(), b.robot().id());
  EXPECT_EQ(a.dof(), b.dof());
  EXPECT_EQ(a.pose_dim(), b.pose_dim());

  const InnConfig& ca = a.inn().config();
  const InnConfig& cb = b.inn().config();
  EXPECT_EQ(ca.dim, cb.dim);
  EXPECT_EQ(ca.blocks, cb.blocks);
  EXPECT_EQ(ca.hidden, cb.hidden);
  EXPECT_EQ(ca.hidden_layers, cb.hidden_layers);
  EXPECT_EQ(ca.clamp, cb.clamp);
  EXPECT_EQ(ca.seed, cb.seed);
  EXPECT_TRUE(same_bits(a.inn().params(), b.inn().params()));
  EXPECT_EQ(a.inn().permutations(), b.inn().permutations());

  EXPECT_EQ(a.prior().mean(), b.prior().mean());
  EXPECT_EQ(a.prior().std(), b.prior().std());
  EXPECT_EQ(a.prior().lower(), b.prior().lower());
  EXPECT_EQ(a.prior().upper(), b.prior().upper());
  EXPECT_EQ(a.prior().has_limits(), b.prior().has_limits());

  expect_same_density(a.density(), b.density());
  EXPECT_EQ(a.method(), b.method());
  EXPECT_EQ(nlohmann::json::parse(a.provenance().recipe_json).value("epochs", -1),
            nlohmann::json::parse(b.provenance().recipe_json).value("epochs", -1));
  EXPECT_EQ(a.provenance().dataset.has_value(), b.provenance().dataset.has_value());
  EXPECT_EQ(a.provenance().summary_json, b.provenance().summary_json);

  // The networks compute the same functions in both directions.
  Rng rng(99);
  const int n = a.dof();
  RowMat<float> in(23, n);
  for (Eigen::Index i = 0; i < in.size(); ++i) {
    in.data()[i] = static_cast<float>(rng.normal());
  }
  RowMat<float> fa(23, n), fb(23, n), ia(23, n), ib(23, n);
  Inn<float>::Workspace wa, wb;
  a.inn().forward(in, fa, wa);
  b.inn().forward(in, fb, wb);
  a.inn().inverse(in, ia, wa);
  b.inn().inverse(in, ib, wb);
  EXPECT_EQ(fa, fb);
  EXPECT_EQ(ia, ib);
  EXPECT_GT((fa - in).cwiseAbs().maxCoeff(), 1e-3f) << "the INN is the identity";
}

inline IkModel round_trip(const IkModel& model) { return decode_model(encode_model(model), kPath); }

// Throws unless `call` throws a FileError whose message names kPath and
// contains every word in `words`.
template <typename Call>
inline void expect_file_error(Call call, const std::vector<std::string>& words,
                              const std::string& path = kPath) {
  try {
    call();
    ADD_FAILURE() << "no FileError thrown";
  } catch (const FileError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr(path));
    EXPECT_EQ(e.path(), path);
    for (const std::string& word : words) EXPECT_THAT(e.what(), ::testing::HasSubstr(word));
  }
}

// Decodes a model file, lets `edit` change the container, re-encodes it and
// expects decode_model to refuse it with `words` in the message.
template <typename Edit>
inline void expect_refused_after(const IkModel& model, Edit edit,
                                 const std::vector<std::string>& words) {
  detail::TensorFile file = detail::decode_safetensors(encode_model(model), kPath);
  edit(file);
  const std::string bytes = detail::encode_safetensors(file);
  expect_file_error([&] { decode_model(bytes, kPath); }, words);
}

inline std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "innik_model_test_" + name;
}

}  // namespace innik::testing
