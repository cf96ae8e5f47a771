// Ex-post density estimation (paper Sec. 3, Step 2): after training, fit a
// density to the latents z = g_z(θ) of the training set.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "innik/data/dataset.hpp"
#include "innik/density/density.hpp"
#include "innik/density/gaussian_mixture.hpp"
#include "innik/nn/inn.hpp"

namespace innik {

// Fits `kind` to the latents of train (N×dof joints, N×m poses):
//   kGaussian            full-covariance Gaussian on z (the paper's choice)
//   kConditionalGaussian joint Gaussian on [x, z], sampled as z | x
//   kGaussianMixture, kConditionalGaussianMixture
//                        EM mixtures as fit_expost_density(spec) with the
//                        default spec (K by BIC, every training row: slow
//                        for 10^6 rows; set spec.max_samples instead)
//   kStandardNormal      N(0, I), nothing fitted (INN 1's protocol)
// report (optional) says whether the covariance had to be regularised.
std::unique_ptr<LatentDensity> fit_expost_density(DensityKind kind, const Inn<float>& inn,
                                                  const Dataset& train,
                                                  GaussianFitReport* report = nullptr);

// Which density to fit, as the CLI's --density names it.
struct ExPostDensitySpec {
  DensityKind kind = DensityKind::kGaussian;
  // Mixtures: K >= 1, or 0 to choose K by BIC over mixture's candidate
  // range (1..10 by default). Must be 0 for the other kinds.
  int components = 0;
  // Fit on the first max_samples rows of the training set only (0: all).
  // The rows are i.i.d. draws, so this is a random subset; EM over ten
  // candidate K on 10^6 rows would take minutes.
  std::int64_t max_samples = 0;
  GaussianMixtureFitOptions mixture;  // EM options (seed, tolerance, ...)
};

// "standard-normal", "gaussian", "conditional-gaussian", "gmm", "gmm:K",
// "conditional-gmm", "conditional-gmm:K" (1 <= K <= kMaxMixtureComponents).
// Throws std::invalid_argument naming "density" otherwise.
ExPostDensitySpec parse_density_spec(const std::string& text);
// The spec's name in the same syntax ("gmm:5", or "gmm" when K is chosen).
std::string density_spec_name(const ExPostDensitySpec& spec);

// What fitting the spec saw: one of the two reports, and a line for people.
struct ExPostFitReport {
  std::int64_t samples = -1;         // training rows fitted
  bool regularized = false;          // some covariance was floored
  GaussianFitReport gaussian;        // Gaussian kinds
  GaussianMixtureFitReport mixture;  // mixture kinds
  std::string message;
};

// Fits spec to the latents of train as above. Throws std::invalid_argument
// naming "spec" (components given for a non-mixture, negative max_samples),
// "train" (sizes that do not fit the INN) or what the fitter names.
std::unique_ptr<LatentDensity> fit_expost_density(const ExPostDensitySpec& spec,
                                                  const Inn<float>& inn, const Dataset& train,
                                                  ExPostFitReport* report = nullptr);

}  // namespace innik
