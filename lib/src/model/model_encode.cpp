// Writing an innik model file (layout: model_format.hpp).

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/safetensors.hpp"
#include "innik/core/version.hpp"
#include "innik/density/gaussian_mixture.hpp"
#include "innik/model/model.hpp"
#include "innik/nn/conditional_sampling.hpp"
#include "model/conditional_model.hpp"
#include "model/model_format.hpp"
#include "model/stored_robot.hpp"
#include "nn/inn_config_json.hpp"

namespace innik {
namespace {

using detail::kModelFormatName;
using detail::layer_name;
using detail::perm_name;
using detail::TensorFile;
using nlohmann::json;

void add_matrix(TensorFile* file, const std::string& name, const Eigen::MatrixXd& matrix) {
  const RowMatrixXd row_major = matrix;  // the file is row-major
  file->tensors[name] = detail::make_tensor(row_major.data(), {row_major.rows(), row_major.cols()});
}

void add_vector(TensorFile* file, const std::string& name, const Eigen::VectorXd& vector) {
  file->tensors[name] = detail::make_tensor(vector.data(), {vector.size()});
}

void append_vector(std::vector<double>* out, const Eigen::VectorXd& v) {
  out->insert(out->end(), v.data(), v.data() + v.size());
}

void append_matrix(std::vector<double>* out, const Eigen::MatrixXd& matrix) {
  const RowMatrixXd row_major = matrix;  // the file is row-major
  out->insert(out->end(), row_major.data(), row_major.data() + row_major.size());
}

void add_density(TensorFile* file, const LatentDensity& density) {
  switch (density.kind()) {
    case DensityKind::kStandardNormal:
      return;
    case DensityKind::kGaussian: {
      const auto* gaussian = dynamic_cast<const Gaussian*>(&density);
      if (gaussian == nullptr) break;
      add_vector(file, "density.mean", gaussian->mean());
      add_matrix(file, "density.covariance", gaussian->covariance());
      return;
    }
    case DensityKind::kConditionalGaussian: {
      const auto* conditional = dynamic_cast<const ConditionalGaussian*>(&density);
      if (conditional == nullptr) break;
      add_vector(file, "density.joint_mean", conditional->joint_mean());
      add_matrix(file, "density.joint_covariance", conditional->joint_covariance());
      return;
    }
    case DensityKind::kGaussianMixture: {
      const auto* mixture = dynamic_cast<const GaussianMixture*>(&density);
      if (mixture == nullptr) break;
      const int k = mixture->components(), d = mixture->dim();
      std::vector<double> means, covs;
      for (int c = 0; c < k; ++c) {
        append_vector(&means, mixture->component(c).mean());
        append_matrix(&covs, mixture->component(c).covariance());
      }
      add_vector(file, "density.weights", mixture->weights());
      file->tensors["density.means"] = detail::make_tensor(means.data(), {k, d});
      file->tensors["density.covariances"] = detail::make_tensor(covs.data(), {k, d, d});
      return;
    }
    case DensityKind::kConditionalGaussianMixture: {
      const auto* mixture = dynamic_cast<const ConditionalGaussianMixture*>(&density);
      if (mixture == nullptr) break;
      const int k = mixture->components(), n = mixture->pose_dim() + mixture->dim();
      std::vector<double> means, covs;
      for (int c = 0; c < k; ++c) {
        append_vector(&means, mixture->component(c).joint_mean());
        append_matrix(&covs, mixture->component(c).joint_covariance());
      }
      add_vector(file, "density.weights", mixture->weights());
      file->tensors["density.joint_means"] = detail::make_tensor(means.data(), {k, n});
      file->tensors["density.joint_covariances"] = detail::make_tensor(covs.data(), {k, n, n});
      return;
    }
  }
  throw std::invalid_argument("density: this density type cannot be stored in a model file");
}

// The ex-post INN's tensors: subnet layers and permutations.
void add_inn(TensorFile* file, const Inn<float>& inn) {
  const Vec<float>& params = inn.params();
  for (Eigen::Index i = 0; i < params.size(); ++i) {
    if (!std::isfinite(params[i])) {
      // The loader refuses non-finite weights, so never write them.
      throw std::invalid_argument("inn: parameter " + std::to_string(i) + " is not finite");
    }
  }
  detail::for_each_layer(inn.layout(), [&](int b, int j, int l, const DenseLayout& d) {
    file->tensors[layer_name(b, j, l, "weight")] =
        detail::make_tensor(params.data() + d.w_offset, {d.in, d.out});
    file->tensors[layer_name(b, j, l, "bias")] =
        detail::make_tensor(params.data() + d.b_offset, {d.out});
  });
  const int n = inn.dim();
  for (std::size_t k = 0; k < inn.permutations().size(); ++k) {
    const auto& perm = inn.permutations()[k];
    const std::vector<std::int64_t> values(perm.begin(), perm.end());
    file->tensors[perm_name(static_cast<int>(k))] = detail::make_tensor(values.data(), {n});
  }
}

}  // namespace

std::string encode_model(const IkModel& model) {
  // The typed dataset recipe is the source of truth for the recipe's
  // "dataset" object (the constructor checked both texts are valid JSON).
  const ModelProvenance& provenance = model.provenance();
  json recipe = json::parse(provenance.recipe_json);
  if (provenance.dataset) {
    if (!recipe.is_object()) recipe = json::object();
    const DatasetRecipe& d = *provenance.dataset;
    recipe["dataset"] = {
        {"samples", d.samples}, {"validation", d.validation}, {"test", d.test}, {"seed", d.seed}};
  }

  TensorFile file;
  auto& meta = file.metadata;
  if (model.conditional()) {
    detail::add_conditional(&file, *model.conditional());
    meta["format_version"] = "2";
  } else {
    add_inn(&file, model.inn());
    add_density(&file, model.density());
    meta["inn"] = detail::inn_config_to_json(model.inn().config()).dump();
    meta["density"] = density_kind_name(model.density().kind());
    meta["format_version"] = "1";  // readable by every innik that reads ex-post models
  }
  add_vector(&file, "prior.mean", model.prior().mean());
  add_vector(&file, "prior.std", model.prior().std());
  add_vector(&file, "prior.lower", model.prior().lower());
  add_vector(&file, "prior.upper", model.prior().upper());
  meta["format"] = kModelFormatName;
  meta["robot"] = model.robot().id();
  detail::add_stored_robot(model.robot(), &meta);  // a URDF chain's text and options
  meta["dof"] = std::to_string(model.robot().dof());
  meta["pose_dim"] = std::to_string(model.robot().pose_dim());
  if (model.prior().kind() == PriorKind::kUniform) meta["prior"] = "uniform";
  meta["method"] = provenance.method;
  meta["recipe"] = recipe.dump();
  meta["summary"] = provenance.summary_json;
  meta["innik_version"] = version();
  return detail::encode_safetensors(file);
}

void save_model(const std::string& path, const IkModel& model) {
  detail::write_file_atomically(path, encode_model(model));
}

}  // namespace innik
