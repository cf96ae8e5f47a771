// Gaussian-mixture latent densities fitted by EM: the ex-post density of
// Ghosh et al. 2020 ("From Variational to Deterministic Autoencoders", whose
// default was a 10-component full-covariance mixture), offered beside the
// paper's single Gaussian.
//
//   GaussianMixture             q(z) = Σ_k π_k N(z; μ_k, Σ_k)
//   ConditionalGaussianMixture  a mixture over [x, z] (pose first), sampled
//                               as z | x: again a mixture, with weights
//                               w_k(x) ∝ π_k N(x; μ_k^x, Σ_k^xx) and the
//                               components' Gaussian conditionals (Schur
//                               complement, as ConditionalGaussian).
//
// Both are immutable after construction and share one instance between
// threads, like the densities of density.hpp. Every per-component factor
// (Cholesky factors, regression matrices, log normalisers, cumulative
// weights) is computed once, at construction; sample() never allocates.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "innik/density/density.hpp"

namespace innik {

// Mixtures hold at most this many components: sampling keeps a weight per
// component on the stack.
inline constexpr int kMaxMixtureComponents = 64;

struct GaussianMixtureFitOptions {
  // EM stops when the mean log-likelihood per sample changes by at most
  // tolerance · max(|ℓ|, 1) between iterations (relative change, with an
  // absolute floor so that ℓ near 0 does not stall it), or after
  // max_iterations (>= 1). tolerance >= 0 and finite.
  int max_iterations = 200;
  double tolerance = 1e-6;
  // Component covariances are regularised as Gaussian::fit regularises its
  // covariance (eigenvalues raised to max(ratio · largest, abs)), and in
  // addition no eigenvalue may fall below data_ratio · the largest
  // eigenvalue of the whole data's covariance: otherwise a component can
  // collapse onto a few (near-)identical points, where the likelihood grows
  // without bound. data_ratio >= 0 and finite.
  GaussianFitOptions regularization;
  double min_eigenvalue_data_ratio = 1e-6;
  // K chosen by fit_best: every K in [min_components, max_components]
  // (1 <= min <= max <= kMaxMixtureComponents; candidates above the sample
  // count are skipped) is fitted and the one with the lowest BIC
  // (Schwarz: -2 log L + p log N, p = K-1 + K·D + K·D(D+1)/2) kept.
  int min_components = 1;
  int max_components = 10;
  // k-means++ initialisation (Arthur & Vassilvitskii 2007) draws from
  // stream (seed, kMixtureInit) of random_streams.hpp; the same data and
  // seed give the same mixture.
  std::uint64_t seed = 0;

  // False, with the reason in *why (when not null), naming the field.
  bool is_valid(std::string* why) const;
};

// What a fit saw.
struct GaussianMixtureFitReport {
  int samples = -1;                // N, rows fitted
  int dim = -1;                    // D, columns fitted ([x, z] for the conditional)
  int components = -1;             // K of the returned mixture
  int iterations = -1;             // EM iterations of the returned fit
  bool converged = false;          // stopped on the tolerance, not max_iterations
  double log_likelihood = 0;       // mean log-likelihood per sample (nats)
  double bic = 0;                  // of the returned fit
  int regularized_components = 0;  // components whose covariance was floored
  // fit_best: every candidate K tried and its BIC (same order); one entry
  // for fit.
  std::vector<int> candidate_components;
  std::vector<double> candidate_bic;
  std::string message;  // one line: K, how chosen, iterations, ℓ, BIC
};

// q(z) = Σ_k π_k N(z; μ_k, Σ_k) over d dimensions.
class GaussianMixture final : public LatentDensity {
 public:
  // weights: K values, 1 <= K <= kMaxMixtureComponents, each finite and
  // > 0, summing to 1 within 1e-9 (kept as given, not renormalised, so a
  // stored mixture reloads bit for bit); means: K vectors of d >= 1 finite
  // values; covariances: K d×d matrices, each as Gaussian requires
  // (finite, symmetric, positive definite). Throws std::invalid_argument
  // naming "weights", "means" or "covariances" (and the component).
  GaussianMixture(Eigen::VectorXd weights, std::vector<Eigen::VectorXd> means,
                  std::vector<Eigen::MatrixXd> covariances);

  // EM with K = components (1 <= K <= min(N, kMaxMixtureComponents)) on the
  // N >= 2 rows of z (N×d, finite). Throws std::invalid_argument naming
  // "components", "z" or "options".
  static GaussianMixture fit(const RowMatrixXd& z, int components,
                             const GaussianMixtureFitOptions& options = {},
                             GaussianMixtureFitReport* report = nullptr);
  // K chosen by BIC over options' candidate range (see there).
  static GaussianMixture fit_best(const RowMatrixXd& z,
                                  const GaussianMixtureFitOptions& options = {},
                                  GaussianMixtureFitReport* report = nullptr);

  DensityKind kind() const override { return DensityKind::kGaussianMixture; }
  int dim() const override { return components_.front().dim(); }
  using LatentDensity::sample;
  // Per draw: a component by inverse CDF of one uniform, then its Gaussian.
  // No allocation.
  void sample(Rng& rng, int k, const double* pose, double* out) const override;
  // log Σ_k exp(log π_k + log N(z; μ_k, Σ_k)), by a running log-sum-exp.
  double log_prob(const double* z, const double* pose) const override;
  std::unique_ptr<LatentDensity> clone() const override;

  int components() const { return static_cast<int>(components_.size()); }
  const Eigen::VectorXd& weights() const { return weights_; }
  const Gaussian& component(int k) const { return components_.at(k); }

 private:
  Eigen::VectorXd weights_, log_weights_, cumulative_;
  std::vector<Gaussian> components_;
};

// A mixture over [x, z] (x: the m pose values first, then the d latent
// values), sampled as z | x.
class ConditionalGaussianMixture final : public LatentDensity {
 public:
  // pose_dim m >= 1; weights as GaussianMixture; joint_means: K vectors of
  // m + d values (d >= 1); joint_covariances: K (m+d)×(m+d) matrices, each
  // as ConditionalGaussian requires. Throws std::invalid_argument naming
  // "pose_dim", "weights", "joint_means" or "joint_covariances".
  ConditionalGaussianMixture(int pose_dim, Eigen::VectorXd weights,
                             std::vector<Eigen::VectorXd> joint_means,
                             std::vector<Eigen::MatrixXd> joint_covariances);

  // EM on the rows of [poses, z] (poses N×m, z N×d, N >= 2, finite) with K
  // components (as GaussianMixture::fit). Throws std::invalid_argument
  // naming "components", "poses", "z" or "options".
  static ConditionalGaussianMixture fit(const RowMatrixXd& poses, const RowMatrixXd& z,
                                        int components,
                                        const GaussianMixtureFitOptions& options = {},
                                        GaussianMixtureFitReport* report = nullptr);
  // K chosen by BIC of the joint fit.
  static ConditionalGaussianMixture fit_best(const RowMatrixXd& poses, const RowMatrixXd& z,
                                             const GaussianMixtureFitOptions& options = {},
                                             GaussianMixtureFitReport* report = nullptr);

  DensityKind kind() const override { return DensityKind::kConditionalGaussianMixture; }
  int dim() const override { return conditionals_.front().dim(); }
  int pose_dim() const override { return m_; }
  using LatentDensity::sample;
  // The k draws share the weights w(pose), computed once per call; then per
  // draw a component and its conditional Gaussian. No allocation.
  void sample(Rng& rng, int k, const double* pose, double* out) const override;
  // log p(z | pose) = log Σ_k w_k(pose) N(z; conditional of component k).
  double log_prob(const double* z, const double* pose) const override;
  std::unique_ptr<LatentDensity> clone() const override;

  int components() const { return static_cast<int>(conditionals_.size()); }
  const Eigen::VectorXd& weights() const { return weights_; }  // π_k
  // Component k over [x, z]: its joint mean and covariance, and its
  // conditional z | x (gain, conditional covariance).
  const ConditionalGaussian& component(int k) const { return conditionals_.at(k); }
  // The weights w_k(pose) of the conditional mixture (K values summing to
  // 1). pose: pose_dim() finite values; otherwise throws
  // std::invalid_argument naming "pose".
  Eigen::VectorXd conditional_weights(const Eigen::VectorXd& pose) const;

 private:
  // log w_k(pose) into out (K values), normalised.
  void log_conditional_weights(const double* pose, double* out) const;

  int m_;
  Eigen::VectorXd weights_, log_weights_;
  std::vector<Gaussian> pose_marginals_;           // N(x; μ_k^x, Σ_k^xx)
  std::vector<ConditionalGaussian> conditionals_;  // z | x of component k
};

}  // namespace innik
