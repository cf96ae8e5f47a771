// Fitting a Gaussian mixture by expectation-maximisation: with K given, or
// the K of least BIC over a range (GaussianMixture::fit, fit_best and their
// conditional forms fit the joint (pose, z) rows with these).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "innik/density/gaussian_mixture.hpp"

namespace innik::detail {

// A mixture's parameters, before GaussianMixture checks them.
struct Mixture {
  Eigen::VectorXd weights;
  std::vector<Eigen::VectorXd> means;
  std::vector<Eigen::MatrixXd> covs;
};

// K components by EM; the options are checked here.
Mixture fit_fixed(const RowMatrixXd& data, int k, const GaussianMixtureFitOptions& options,
                  GaussianMixtureFitReport* report);

// The candidate of least BIC over options.min_components..max_components.
Mixture fit_by_bic(const RowMatrixXd& data, const GaussianMixtureFitOptions& options,
                   GaussianMixtureFitReport* report);

}  // namespace innik::detail
