// An ex-post model of the paper's 3-joint arm whose answers are known by
// hand: a one-block network fresh from its constructor is the identity (its
// subnets' last layers start at zero), so inverting [x, y, z] gives the
// joint vector (x, y, z) itself (in float); a Gaussian of negligible
// variance (σ = 1e-8) puts every latent at one value.
#pragma once

#include <memory>

#include "innik/density/density.hpp"
#include "innik/model/model.hpp"

namespace innik::testing {

inline std::shared_ptr<const Robot> three_joint_arm() {
  return std::make_shared<PlanarChain>(paper_arm(3));
}

inline std::shared_ptr<const LatentDensity> point_density(double z) {
  return std::make_shared<Gaussian>(Eigen::VectorXd::Constant(1, z),
                                    Eigen::MatrixXd::Constant(1, 1, 1e-16));
}

inline IkModel identity_model(std::shared_ptr<const LatentDensity> density) {
  InnConfig c;
  c.dim = 3;
  c.blocks = 1;
  c.hidden = 8;
  c.seed = 1;
  ModelProvenance provenance;
  provenance.method = "expost";
  return IkModel(three_joint_arm(), JointPrior::paper(3), Inn<float>(c), std::move(density),
                 provenance);
}

// A value as the float network sees it.
inline double as_float(double v) { return double(float(v)); }

}  // namespace innik::testing
