// IkModel: a robot, its joint prior, the trained INN and the latent density,
// checked to fit together. Its file format: model_format.hpp.

#include "innik/model/model.hpp"

#include <stdexcept>
#include <string>
#include <utility>

#include "innik/nn/conditional_sampling.hpp"
#include "model/model_format.hpp"

namespace innik {
namespace {

using detail::is_valid_model_json;

// The consistency of a model's parts; throws std::invalid_argument naming
// the part.
void check_model(const Robot* robot, const JointPrior& prior, const Inn<float>& inn,
                 const LatentDensity* density, const ConditionalInn<float>* conditional) {
  if (!robot) throw std::invalid_argument("robot: the model has no robot");
  if (!density) {
    throw std::invalid_argument("density: the model has no latent density");
  }
  const int n = robot->dof(), m = robot->pose_dim();
  const std::string robot_text = " of robot " + robot->id();
  if (inn.dim() != n) {
    throw std::invalid_argument("inn: dim " + std::to_string(inn.dim()) + " does not match dof " +
                                std::to_string(n) + robot_text);
  }
  if (prior.dof() != n) {
    throw std::invalid_argument("prior: " + std::to_string(prior.dof()) + " joints, expected dof " +
                                std::to_string(n) + robot_text);
  }
  if (n - m < 1) {
    throw std::invalid_argument("robot: pose_dim " + std::to_string(m) +
                                " leaves no latent dimension for dof " + std::to_string(n));
  }
  if (density->dim() != n - m) {
    throw std::invalid_argument("density: dim " + std::to_string(density->dim()) +
                                ", expected dof - pose_dim = " + std::to_string(n) + " - " +
                                std::to_string(m) + " = " + std::to_string(n - m));
  }
  if (conditional) {
    const int features = robot->pose_feature_dim() + (conditional->config().softflow ? 1 : 0);
    if (conditional->dof() != n || conditional->cond_dim() != features) {
      throw std::invalid_argument("conditional: dof " + std::to_string(conditional->dof()) +
                                  " and cond_dim " + std::to_string(conditional->cond_dim()) +
                                  ", expected " + std::to_string(n) + " and " +
                                  std::to_string(features) + robot_text);
    }
  }
  if (density->conditional() && density->pose_dim() != m) {
    throw std::invalid_argument("density: conditioned on a pose of dimension " +
                                std::to_string(density->pose_dim()) + ", expected pose_dim " +
                                std::to_string(m) + robot_text);
  }
}

}  // namespace

IkModel::IkModel(std::shared_ptr<const Robot> robot, JointPrior prior, Inn<float> inn,
                 std::shared_ptr<const LatentDensity> density, ModelProvenance provenance,
                 std::shared_ptr<const ConditionalInn<float>> conditional)
    : robot_(std::move(robot)),
      prior_(std::move(prior)),
      inn_(std::move(inn)),
      density_(std::move(density)),
      provenance_(std::move(provenance)),
      conditional_(std::move(conditional)) {
  check_model(robot_.get(), prior_, inn_, density_.get(), conditional_.get());
  if (!is_valid_model_json(provenance_.recipe_json)) {
    throw std::invalid_argument("provenance: recipe_json is not valid JSON");
  }
  if (!is_valid_model_json(provenance_.summary_json)) {
    throw std::invalid_argument("provenance: summary_json is not valid JSON");
  }
}

IkModel IkModel::with_density(std::shared_ptr<const LatentDensity> density,
                              ModelProvenance provenance) const {
  return IkModel(robot_, prior_, inn_, std::move(density), std::move(provenance), conditional_);
}

}  // namespace innik
