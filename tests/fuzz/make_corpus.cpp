// Writes the fuzzers' seed corpus: small but real model files and dataset
// caches, made by the library's own writers (save_model, save_dataset), one
// per density kind and a few shapes, so that every decoder branch starts
// from a valid file, and files whose values overflow the float network
// (issue 17). Deterministic: rerunning rewrites the same bytes.
//
//   innik_fuzz_make_corpus tests/fuzz/corpus
#include <cstdio>
#include <memory>
#include <string>

#include "innik/data/dataset.hpp"
#include "innik/density/gaussian_mixture.hpp"
#include "innik/model/model.hpp"
#include "overflow_models.hpp"

namespace {

using namespace innik;

IkModel tiny_model(int dof, int blocks, int hidden, int hidden_layers, DensityKind kind,
                   bool limits) {
  auto robot = std::make_shared<PlanarChain>(paper_arm(dof));
  JointPrior prior = JointPrior::paper(dof);
  if (limits) {
    prior =
        JointPrior(Eigen::VectorXd::Zero(dof), Eigen::VectorXd::Constant(dof, 0.5),
                   Eigen::VectorXd::Constant(dof, -3.0), Eigen::VectorXd::Constant(dof, 3.0));
  }
  InnConfig c;
  c.dim = dof;
  c.blocks = blocks;
  c.hidden = hidden;
  c.hidden_layers = hidden_layers;
  c.seed = 7;
  const int m = robot->pose_dim(), d = dof - m;
  std::shared_ptr<const LatentDensity> density;
  switch (kind) {
    case DensityKind::kStandardNormal:
      density = std::make_unique<StandardNormal>(d);
      break;
    case DensityKind::kGaussian:
      density = std::make_unique<Gaussian>(Eigen::VectorXd::Constant(d, 0.1),
                                                 Eigen::MatrixXd::Identity(d, d) * 0.5);
      break;
    case DensityKind::kConditionalGaussian: {
      Eigen::MatrixXd cov = Eigen::MatrixXd::Identity(dof, dof);
      cov(0, dof - 1) = cov(dof - 1, 0) = 0.3;
      density = std::make_unique<ConditionalGaussian>(m, Eigen::VectorXd::Zero(dof), cov);
      break;
    }
    case DensityKind::kGaussianMixture:
      density = std::make_unique<GaussianMixture>(
          Eigen::Vector2d(0.25, 0.75),
          std::vector<Eigen::VectorXd>{Eigen::VectorXd::Constant(d, -0.5),
                                       Eigen::VectorXd::Constant(d, 0.5)},
          std::vector<Eigen::MatrixXd>{Eigen::MatrixXd::Identity(d, d) * 0.2,
                                       Eigen::MatrixXd::Identity(d, d) * 0.4});
      break;
    case DensityKind::kConditionalGaussianMixture:
      density = std::make_unique<ConditionalGaussianMixture>(
          m, Eigen::Vector2d(0.5, 0.5),
          std::vector<Eigen::VectorXd>{Eigen::VectorXd::Constant(dof, -0.2),
                                       Eigen::VectorXd::Constant(dof, 0.3)},
          std::vector<Eigen::MatrixXd>{Eigen::MatrixXd::Identity(dof, dof),
                                       Eigen::MatrixXd::Identity(dof, dof) * 0.5});
      break;
  }
  ModelProvenance provenance;
  provenance.method = "expost";
  provenance.dataset = DatasetRecipe{2000, 100, 100, 0};
  provenance.summary_json = R"({"epochs":0,"history":[]})";
  return IkModel(robot, prior, Inn<float>(c), density, provenance);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR (writes CORPUS_DIR/{model,dataset}/*)\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  save_model(dir + "/model/planar3-standard-normal.innik",
             tiny_model(3, 1, 2, 0, DensityKind::kStandardNormal, false));
  save_model(dir + "/model/planar4-gaussian.innik",
             tiny_model(4, 2, 4, 1, DensityKind::kGaussian, false));
  save_model(dir + "/model/planar5-conditional-limits.innik",
             tiny_model(5, 3, 3, 1, DensityKind::kConditionalGaussian, true));
  save_model(dir + "/model/planar4-gmm.innik",
             tiny_model(4, 1, 3, 1, DensityKind::kGaussianMixture, false));
  save_model(dir + "/model/planar4-conditional-gmm.innik",
             tiny_model(4, 1, 2, 0, DensityKind::kConditionalGaussianMixture, false));
  // Finite doubles that overflow the float network: the loader's range
  // check must refuse each, whatever the mutations around it.
  for (const auto& [name, model] : testing_support::float_overflow_models(
           tiny_model(4, 2, 4, 1, DensityKind::kGaussian, false))) {
    save_model(dir + "/model/overflow-" + name + ".innik", model);
  }
  for (const int dof : {2, 4}) {
    DatasetOptions o;
    o.samples = dof == 2 ? 3 : 12;
    o.validation = 1;
    o.test = 1;
    o.seed = 3;
    const PlanarChain arm = paper_arm(dof);
    save_dataset(dir + "/dataset/planar" + std::to_string(dof) + ".cache",
                 generate_dataset(arm, JointPrior::paper(dof), o));
  }
  return 0;
}
