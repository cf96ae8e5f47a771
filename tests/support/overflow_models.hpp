// Model files whose values are finite doubles but overflow the float
// network (issue 17, case 5): the loader must refuse each. Shared by the
// model tests, the CLI suite and the fuzzers' corpus.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "innik/density/density.hpp"
#include "innik/model/model.hpp"
#include "innik/robot/kinematics.hpp"

namespace innik::testing_support {

// (name, model) pairs made from a valid `base`; each names what overflows.
inline std::vector<std::pair<std::string, IkModel>> float_overflow_models(const IkModel& base) {
  std::vector<std::pair<std::string, IkModel>> out;
  const int n = base.dof(), d = base.latent_dim();
  const auto density = [&] { return std::shared_ptr<const LatentDensity>(base.density().clone()); };
  {
    Inn<float> inn = base.inn();  // every weight and bias x 1e6: products reach inf
    inn.params() *= 1e6f;
    out.emplace_back("weights-x1e6", IkModel(base.shared_robot(), base.prior(), inn, density(),
                                             base.provenance()));
  }
  {
    Inn<float> inn = base.inn();  // biases (and weights) of 3e38, just below float's max
    for (Eigen::Index i = 0; i < inn.params().size(); i += 7) inn.params()[i] = 3e38f;
    out.emplace_back("bias-3e38", IkModel(base.shared_robot(), base.prior(), inn, density(),
                                          base.provenance()));
  }
  {
    // A latent mean beyond float.
    out.emplace_back("density-mean-1e39",
                     base.with_density(std::make_shared<Gaussian>(Eigen::VectorXd::Constant(d, 1e39),
                                                                  Eigen::MatrixXd::Identity(d, d)),
                                       base.provenance()));
  }
  {
    // A link of 1e308: poses beyond float.
    std::vector<double> links(static_cast<std::size_t>(n), 1.0);
    links[0] = 1e308;
    out.emplace_back("links-1e308", IkModel(std::make_shared<PlanarChain>(links), base.prior(),
                                            base.inn(), density(), base.provenance()));
  }
  return out;
}

}  // namespace innik::testing_support
