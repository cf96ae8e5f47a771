#include "model/model_format.hpp"

namespace innik::detail {
namespace {

// The layer shapes of one subnet, as Mlp lays them out. Used only to check
// the file before the INN (whose size the file dictates) is allocated; the
// weights are then copied against the INN's own layout.
void add_subnet_specs(int block, int net, int in, int out, const InnConfig& config,
                      std::vector<TensorSpec>* specs) {
  int prev = in;
  for (int l = 0; l <= config.hidden_layers; ++l) {
    const int next = l == config.hidden_layers ? out : config.hidden;
    specs->push_back({layer_name(block, net, l, "weight"), DType::F32, {prev, next}});
    specs->push_back({layer_name(block, net, l, "bias"), DType::F32, {next}});
    prev = next;
  }
}

}  // namespace

std::vector<TensorSpec> prior_tensors(int n) {
  std::vector<TensorSpec> specs;
  for (const char* name : {"prior.mean", "prior.std", "prior.lower", "prior.upper"}) {
    specs.push_back({name, DType::F64, {n}});
  }
  return specs;
}

std::vector<TensorSpec> expected_tensors(const InnConfig& config, int dof, int m,
                                         DensityKind kind, int k) {
  std::vector<TensorSpec> specs;
  const int n = config.dim;  // the width: dof, or more with padding
  const int d1 = n / 2, d2 = n - d1;
  for (int k = 0; k < config.blocks; ++k) {
    add_subnet_specs(k, 1, d1, 2 * d2, config, &specs);
    add_subnet_specs(k, 2, d2, 2 * d1, config, &specs);
  }
  for (int k = 0; k + 1 < config.blocks; ++k) {
    specs.push_back({perm_name(k), DType::I64, {n}});
  }
  for (TensorSpec& spec : prior_tensors(dof)) specs.push_back(std::move(spec));
  const int d = n - m;
  switch (kind) {
    case DensityKind::kStandardNormal:
      break;
    case DensityKind::kGaussian:
      specs.push_back({"density.mean", DType::F64, {d}});
      specs.push_back({"density.covariance", DType::F64, {d, d}});
      break;
    case DensityKind::kConditionalGaussian:
      specs.push_back({"density.joint_mean", DType::F64, {n}});
      specs.push_back({"density.joint_covariance", DType::F64, {n, n}});
      break;
    case DensityKind::kGaussianMixture:
      specs.push_back({"density.weights", DType::F64, {k}});
      specs.push_back({"density.means", DType::F64, {k, d}});
      specs.push_back({"density.covariances", DType::F64, {k, d, d}});
      break;
    case DensityKind::kConditionalGaussianMixture:
      specs.push_back({"density.weights", DType::F64, {k}});
      specs.push_back({"density.joint_means", DType::F64, {k, n}});
      specs.push_back({"density.joint_covariances", DType::F64, {k, n, n}});
      break;
  }
  return specs;
}

}  // namespace innik::detail
