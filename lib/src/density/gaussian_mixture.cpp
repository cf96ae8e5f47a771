#include "innik/density/gaussian_mixture.hpp"

#include "innik/core/random_streams.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "density/fit_data.hpp"
#include "density/mixture_em.hpp"

namespace innik {
namespace {

using detail::fit_by_bic;
using detail::fit_fixed;
using detail::Mixture;

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

[[noreturn]] void fail(const std::ostringstream& msg) { throw std::invalid_argument(msg.str()); }

// Running log-sum-exp: add(v) for each term, then value(); no storage.
class LogSumExp {
 public:
  void add(double v) {
    if (v == kNegInf) return;
    if (v > max_) {
      sum_ = sum_ * std::exp(max_ - v) + 1.0;
      max_ = v;
    } else {
      sum_ += std::exp(v - max_);
    }
  }
  double value() const { return max_ == kNegInf ? kNegInf : max_ + std::log(sum_); }

 private:
  double max_ = kNegInf, sum_ = 0;
};

// Index of the first cumulative weight above u (u in [0, 1)); the last
// component when rounding left the total just below 1.
int pick_component(const double* cumulative, int k, double u) {
  for (int i = 0; i + 1 < k; ++i) {
    if (u < cumulative[i]) return i;
  }
  return k - 1;
}

void check_weights(const Eigen::VectorXd& weights) {
  const Eigen::Index k = weights.size();
  if (k < 1 || k > kMaxMixtureComponents) {
    std::ostringstream msg;
    msg << "weights: expected 1 to " << kMaxMixtureComponents << " values (one per component), got "
        << k;
    fail(msg);
  }
  double sum = 0;
  for (Eigen::Index i = 0; i < k; ++i) {
    if (!std::isfinite(weights[i]) || weights[i] <= 0) {
      std::ostringstream msg;
      msg << "weights: expected finite values > 0, entry " << i << " is " << weights[i];
      fail(msg);
    }
    sum += weights[i];
  }
  if (std::abs(sum - 1.0) > 1e-9) {
    std::ostringstream msg;
    msg.precision(17);
    msg << "weights: expected them to sum to 1 (within 1e-9), the sum is " << sum;
    fail(msg);
  }
}

void check_count(std::size_t got, Eigen::Index k, const char* arg) {
  if (static_cast<Eigen::Index>(got) != k) {
    std::ostringstream msg;
    msg << arg << ": expected " << k << " components (one per weight), got " << got;
    fail(msg);
  }
}

// The constructor of a component names its own argument ("mean: ...",
// "joint_covariance: ..."); rethrow naming the mixture's argument and the
// component instead.
[[noreturn]] void rethrow_component(const std::invalid_argument& e, int k, const char* mean_arg,
                                    const char* cov_arg, const std::string& mean_prefix) {
  const std::string what = e.what();
  const bool about_mean = what.rfind(mean_prefix, 0) == 0;
  std::ostringstream msg;
  msg << (about_mean ? mean_arg : cov_arg) << ": component " << k << ": " << what;
  fail(msg);
}

RowMatrixXd joint_rows(const RowMatrixXd& poses, const RowMatrixXd& z) {
  detail::check_fit_data(poses, "poses", "to fit a mixture");
  detail::check_fit_data(z, "z", "to fit a mixture");
  if (poses.rows() != z.rows()) {
    std::ostringstream msg;
    msg << "z: expected as many rows as poses (" << poses.rows() << "), got " << z.rows();
    fail(msg);
  }
  RowMatrixXd joint(poses.rows(), poses.cols() + z.cols());
  joint << poses, z;
  return joint;
}

}  // namespace

// ---------------------------------------------------------------- GaussianMixture

GaussianMixture::GaussianMixture(Eigen::VectorXd weights, std::vector<Eigen::VectorXd> means,
                                 std::vector<Eigen::MatrixXd> covariances)
    : weights_(std::move(weights)) {
  check_weights(weights_);
  const Eigen::Index k = weights_.size();
  check_count(means.size(), k, "means");
  check_count(covariances.size(), k, "covariances");
  for (Eigen::Index c = 1; c < k; ++c) {
    if (means[c].size() != means[0].size()) {
      std::ostringstream msg;
      msg << "means: component " << c << " has " << means[c].size() << " values, component 0 has "
          << means[0].size();
      fail(msg);
    }
  }
  for (Eigen::Index c = 0; c < k; ++c) {
    try {
      components_.emplace_back(std::move(means[c]), std::move(covariances[c]));
    } catch (const std::invalid_argument& e) {
      rethrow_component(e, static_cast<int>(c), "means", "covariances", "mean");
    }
  }
  log_weights_ = weights_.array().log();
  cumulative_.resize(k);
  double acc = 0;
  for (Eigen::Index c = 0; c < k; ++c) cumulative_[c] = acc += weights_[c];
}

GaussianMixture GaussianMixture::fit(const RowMatrixXd& z, int components,
                                     const GaussianMixtureFitOptions& options,
                                     GaussianMixtureFitReport* report) {
  detail::check_fit_data(z, "z", "to fit a mixture");
  Mixture m = fit_fixed(z, components, options, report);
  return GaussianMixture(std::move(m.weights), std::move(m.means), std::move(m.covs));
}

GaussianMixture GaussianMixture::fit_best(const RowMatrixXd& z,
                                          const GaussianMixtureFitOptions& options,
                                          GaussianMixtureFitReport* report) {
  detail::check_fit_data(z, "z", "to fit a mixture");
  Mixture m = fit_by_bic(z, options, report);
  return GaussianMixture(std::move(m.weights), std::move(m.means), std::move(m.covs));
}

void GaussianMixture::sample(Rng& rng, int k, const double* /*pose*/, double* out) const {
  if (k < 0) {
    std::ostringstream msg;
    msg << "k: expected >= 0 draws, got " << k;
    fail(msg);
  }
  if (k > 0 && out == nullptr) {
    throw std::invalid_argument("out: expected a buffer of k*dim doubles, got nullptr");
  }
  const int d = dim(), n = components();
  for (int r = 0; r < k; ++r) {
    const int c = pick_component(cumulative_.data(), n, rng.uniform());
    components_[c].sample(rng, 1, nullptr, out + static_cast<std::size_t>(r) * d);
  }
}

double GaussianMixture::log_prob(const double* z, const double* /*pose*/) const {
  if (z == nullptr) throw std::invalid_argument("z: expected dim() values, got nullptr");
  LogSumExp lse;
  for (int c = 0; c < components(); ++c) {
    lse.add(log_weights_[c] + components_[c].log_prob(z, nullptr));
  }
  return lse.value();
}

std::unique_ptr<LatentDensity> GaussianMixture::clone() const {
  return std::make_unique<GaussianMixture>(*this);
}

// ---------------------------------------------------------------- ConditionalGaussianMixture

ConditionalGaussianMixture::ConditionalGaussianMixture(
    int pose_dim, Eigen::VectorXd weights, std::vector<Eigen::VectorXd> joint_means,
    std::vector<Eigen::MatrixXd> joint_covariances)
    : m_(pose_dim), weights_(std::move(weights)) {
  if (pose_dim < 1) {
    std::ostringstream msg;
    msg << "pose_dim: expected >= 1, got " << pose_dim;
    fail(msg);
  }
  check_weights(weights_);
  const Eigen::Index k = weights_.size();
  check_count(joint_means.size(), k, "joint_means");
  check_count(joint_covariances.size(), k, "joint_covariances");
  for (Eigen::Index c = 0; c < k; ++c) {
    if (c > 0 && joint_means[c].size() != joint_means[0].size()) {
      std::ostringstream msg;
      msg << "joint_means: component " << c << " has " << joint_means[c].size()
          << " values, component 0 has " << joint_means[0].size();
      fail(msg);
    }
    try {
      conditionals_.emplace_back(pose_dim, joint_means[c], joint_covariances[c]);
    } catch (const std::invalid_argument& e) {
      rethrow_component(e, static_cast<int>(c), "joint_means", "joint_covariances", "joint_mean");
    }
    // The pose block of a positive definite joint is positive definite.
    const ConditionalGaussian& cg = conditionals_.back();
    pose_marginals_.emplace_back(cg.joint_mean().head(m_),
                                 cg.joint_covariance().topLeftCorner(m_, m_));
  }
  log_weights_ = weights_.array().log();
}

ConditionalGaussianMixture ConditionalGaussianMixture::fit(const RowMatrixXd& poses,
                                                           const RowMatrixXd& z, int components,
                                                           const GaussianMixtureFitOptions& options,
                                                           GaussianMixtureFitReport* report) {
  const RowMatrixXd joint = joint_rows(poses, z);
  Mixture m = fit_fixed(joint, components, options, report);
  return ConditionalGaussianMixture(static_cast<int>(poses.cols()), std::move(m.weights),
                                    std::move(m.means), std::move(m.covs));
}

ConditionalGaussianMixture ConditionalGaussianMixture::fit_best(
    const RowMatrixXd& poses, const RowMatrixXd& z, const GaussianMixtureFitOptions& options,
    GaussianMixtureFitReport* report) {
  const RowMatrixXd joint = joint_rows(poses, z);
  Mixture m = fit_by_bic(joint, options, report);
  return ConditionalGaussianMixture(static_cast<int>(poses.cols()), std::move(m.weights),
                                    std::move(m.means), std::move(m.covs));
}

void ConditionalGaussianMixture::log_conditional_weights(const double* pose, double* out) const {
  LogSumExp lse;
  for (int c = 0; c < components(); ++c) {
    out[c] = log_weights_[c] + pose_marginals_[c].log_prob(pose, nullptr);
    lse.add(out[c]);
  }
  const double total = lse.value();
  for (int c = 0; c < components(); ++c) out[c] -= total;
}

void ConditionalGaussianMixture::sample(Rng& rng, int k, const double* pose, double* out) const {
  if (k < 0) {
    std::ostringstream msg;
    msg << "k: expected >= 0 draws, got " << k;
    fail(msg);
  }
  if (k > 0 && out == nullptr) {
    throw std::invalid_argument("out: expected a buffer of k*dim doubles, got nullptr");
  }
  if (pose == nullptr) {
    throw std::invalid_argument(
        "pose: expected pose_dim() values for a conditional density, got nullptr");
  }
  const int d = dim(), n = components();
  std::array<double, kMaxMixtureComponents> cumulative;
  log_conditional_weights(pose, cumulative.data());
  double acc = 0;
  for (int c = 0; c < n; ++c) cumulative[c] = acc += std::exp(cumulative[c]);
  for (int r = 0; r < k; ++r) {
    const int c = pick_component(cumulative.data(), n, rng.uniform() * acc);
    conditionals_[c].sample(rng, 1, pose, out + static_cast<std::size_t>(r) * d);
  }
}

double ConditionalGaussianMixture::log_prob(const double* z, const double* pose) const {
  if (z == nullptr) throw std::invalid_argument("z: expected dim() values, got nullptr");
  if (pose == nullptr) {
    throw std::invalid_argument(
        "pose: expected pose_dim() values for a conditional density, got nullptr");
  }
  std::array<double, kMaxMixtureComponents> log_w;
  log_conditional_weights(pose, log_w.data());
  LogSumExp lse;
  for (int c = 0; c < components(); ++c) {
    lse.add(log_w[c] + conditionals_[c].log_prob(z, pose));
  }
  return lse.value();
}

Eigen::VectorXd ConditionalGaussianMixture::conditional_weights(const Eigen::VectorXd& pose) const {
  if (pose.size() != m_ || !pose.allFinite()) {
    std::ostringstream msg;
    msg << "pose: expected " << m_ << " finite values, got " << pose.size()
        << (pose.allFinite() ? "" : " (not all finite)");
    fail(msg);
  }
  std::array<double, kMaxMixtureComponents> log_w;
  log_conditional_weights(pose.data(), log_w.data());
  Eigen::VectorXd w(components());
  for (int c = 0; c < components(); ++c) w[c] = std::exp(log_w[c]);
  return w;
}

std::unique_ptr<LatentDensity> ConditionalGaussianMixture::clone() const {
  return std::make_unique<ConditionalGaussianMixture>(*this);
}

}  // namespace innik
