// IkModel: a robot, its joint prior, the trained INN and the latent density,
// checked to fit together. Its file format: model_format.hpp.

#include "innik/model/model.hpp"

#include <stdexcept>
#include <string>
#include <utility>

#include "model/model_format.hpp"

namespace innik {
namespace {

using detail::is_valid_model_json;

std::string robot_text(const Robot& robot) { return " of robot " + robot.id(); }

void check_common(const Robot* robot, const JointPrior& prior) {
  if (!robot) throw std::invalid_argument("robot: the model has no robot");
  if (prior.dof() != robot->dof()) {
    throw std::invalid_argument("prior: " + std::to_string(prior.dof()) + " joints, expected dof " +
                                std::to_string(robot->dof()) + robot_text(*robot));
  }
}

// The consistency of an ex-post model's parts; throws std::invalid_argument
// naming the part.
void check_expost(const Robot& robot, const Inn<float>& inn, const LatentDensity* density) {
  if (!density) {
    throw std::invalid_argument("density: the model has no latent density");
  }
  // The network's width is the joints plus any padding; its outputs are
  // the pose features and the latents (robot/feature_view.hpp).
  const int n = robot.dof(), w = inn.dim(), m = robot.pose_feature_dim();
  if (w < n) {
    throw std::invalid_argument("inn: dim " + std::to_string(w) + " is less than dof " +
                                std::to_string(n) + robot_text(robot));
  }
  if (w - m < 1) {
    throw std::invalid_argument("inn: dim " + std::to_string(w) + " leaves no latent dimension "
                                "beside " + std::to_string(m) + " pose features" +
                                robot_text(robot));
  }
  if (density->dim() != w - m) {
    throw std::invalid_argument("density: dim " + std::to_string(density->dim()) +
                                ", expected width - pose features = " + std::to_string(w) +
                                " - " + std::to_string(m) + " = " + std::to_string(w - m));
  }
  if (density->conditional() && density->pose_dim() != m) {
    throw std::invalid_argument("density: conditioned on a pose of dimension " +
                                std::to_string(density->pose_dim()) + ", expected " +
                                std::to_string(m) + " pose features" + robot_text(robot));
  }
}

void check_conditional(const Robot& robot, const ConditionalInn<float>* conditional) {
  if (!conditional) throw std::invalid_argument("conditional: the network is null");
  const int features = robot.pose_feature_dim() + (conditional->config().softflow ? 1 : 0);
  if (conditional->dof() != robot.dof() || conditional->cond_dim() != features) {
    throw std::invalid_argument("conditional: dof " + std::to_string(conditional->dof()) +
                                " and cond_dim " + std::to_string(conditional->cond_dim()) +
                                ", expected " + std::to_string(robot.dof()) + " and " +
                                std::to_string(features) + robot_text(robot));
  }
}

void check_provenance(const ModelProvenance& provenance) {
  if (!is_valid_model_json(provenance.recipe_json)) {
    throw std::invalid_argument("provenance: recipe_json is not valid JSON");
  }
  if (!is_valid_model_json(provenance.summary_json)) {
    throw std::invalid_argument("provenance: summary_json is not valid JSON");
  }
}

}  // namespace

IkModel::IkModel(std::shared_ptr<const Robot> robot, JointPrior prior, Inn<float> inn,
                 std::shared_ptr<const LatentDensity> density, ModelProvenance provenance)
    : robot_(std::move(robot)),
      prior_(std::move(prior)),
      inn_(std::move(inn)),
      density_(std::move(density)),
      provenance_(std::move(provenance)) {
  check_common(robot_.get(), prior_);
  check_expost(*robot_, *inn_, density_.get());
  check_provenance(provenance_);
}

IkModel::IkModel(std::shared_ptr<const Robot> robot, JointPrior prior,
                 std::shared_ptr<const ConditionalInn<float>> conditional,
                 ModelProvenance provenance)
    : robot_(std::move(robot)),
      prior_(std::move(prior)),
      provenance_(std::move(provenance)),
      conditional_(std::move(conditional)) {
  check_common(robot_.get(), prior_);
  check_conditional(*robot_, conditional_.get());
  check_provenance(provenance_);
}

const Inn<float>& IkModel::inn() const {
  if (!inn_) throw std::logic_error("inn: a conditional model has no ex-post network");
  return *inn_;
}

const LatentDensity& IkModel::density() const {
  if (!density_) throw std::logic_error("density: a conditional model has no ex-post density");
  return *density_;
}

int IkModel::latent_dim() const {
  return conditional_ ? conditional_->dim() : inn_->dim() - robot_->pose_feature_dim();
}

int IkModel::network_width() const { return conditional_ ? conditional_->dim() : inn_->dim(); }

IkModel IkModel::with_density(std::shared_ptr<const LatentDensity> density,
                              ModelProvenance provenance) const {
  if (conditional_) {
    throw std::invalid_argument("density: a conditional model has no ex-post density to replace");
  }
  return IkModel(robot_, prior_, *inn_, std::move(density), std::move(provenance));
}

}  // namespace innik
