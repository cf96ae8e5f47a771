#include "density/mixture_em.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "innik/core/random_streams.hpp"

namespace innik {
namespace detail {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;  // log(2π)
// A component whose responsibilities sum to less than this share of N keeps
// its previous mean and covariance (nothing to estimate them from) and this
// weight, so that every weight stays > 0.
constexpr double kMinComponentShare = 1e-10;

[[noreturn]] void fail(const std::ostringstream& msg) { throw std::invalid_argument(msg.str()); }

void check_components(int components, Eigen::Index n) {
  if (components < 1 || components > kMaxMixtureComponents || components > n) {
    std::ostringstream msg;
    msg << "components: expected 1 <= K <= min(samples " << n << ", " << kMaxMixtureComponents
        << "), got " << components;
    fail(msg);
  }
}

void check_options(const GaussianMixtureFitOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument("options: " + why);
}

// ----------------------------------------------------------------- EM

struct EmResult {
  Mixture mixture;
  int iterations = 0;
  bool converged = false;
  double mean_log_likelihood = 0;
  int regularized = 0;
};

class EmFitter {
 public:
  EmFitter(const RowMatrixXd& data, const GaussianMixtureFitOptions& options)
      : x_(data), options_(options) {
    const Eigen::Index n = x_.rows();
    data_mean_ = x_.colwise().mean().transpose();
    const RowMatrixXd centered = x_.rowwise() - data_mean_.transpose();
    data_cov_ = (centered.transpose() * centered) / static_cast<double>(n - 1);
    data_cov_ = 0.5 * (data_cov_ + data_cov_.transpose());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(data_cov_);
    const double largest = std::max(eig.eigenvalues().maxCoeff(), 0.0);
    data_floor_ = options.min_eigenvalue_data_ratio * largest;
    bool unused = false;
    data_cov_ = regularized(data_cov_, &unused);
  }

  EmResult fit(int k) const {
    Mixture mix = initial_mixture(k);
    EmResult result;
    Eigen::MatrixXd resp(x_.rows(), k);
    double previous = 0;
    for (int iteration = 0;; ++iteration) {
      const double ll = e_step(mix, &resp);
      result.mean_log_likelihood = ll;
      result.iterations = iteration;
      if (iteration > 0 &&
          std::abs(ll - previous) <= options_.tolerance * std::max(std::abs(ll), 1.0)) {
        result.converged = true;
        break;
      }
      if (iteration == options_.max_iterations) break;
      previous = ll;
      result.regularized = m_step(resp, &mix);
    }
    result.mixture = std::move(mix);
    return result;
  }

 private:
  // Eigenvalues raised to the larger of the Gaussian floor (relative to the
  // matrix's own largest eigenvalue) and the data floor.
  Eigen::MatrixXd regularized(const Eigen::MatrixXd& cov, bool* raised) const {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);
    const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
    const GaussianFitOptions& r = options_.regularization;
    const double floor =
        std::max({r.min_eigenvalue_ratio * std::max(lambda[lambda.size() - 1], 0.0),
                  r.min_eigenvalue_abs, data_floor_});
    *raised = lambda[0] < floor;
    if (!*raised) return cov;
    const Eigen::MatrixXd& v = eig.eigenvectors();
    Eigen::MatrixXd out = v * lambda.cwiseMax(floor).asDiagonal() * v.transpose();
    return 0.5 * (out + out.transpose());
  }

  // k-means++ centres (D² sampling), then every row to its nearest centre
  // and one M-step from those hard assignments.
  Mixture initial_mixture(int k) const {
    const Eigen::Index n = x_.rows();
    Rng rng(stream_seed(options_.seed, StreamDomain::kMixtureInit));
    std::vector<Eigen::Index> centres;
    centres.push_back(static_cast<Eigen::Index>(rng.uniform_int(n)));
    Eigen::VectorXd d2 = (x_.rowwise() - x_.row(centres[0])).rowwise().squaredNorm();
    while (static_cast<int>(centres.size()) < k) {
      const double total = d2.sum();
      Eigen::Index pick = 0;
      if (!(total > 0)) {
        pick = static_cast<Eigen::Index>(rng.uniform_int(n));  // all rows coincide
      } else {
        const double u = rng.uniform() * total;
        double acc = 0;
        pick = n - 1;
        for (Eigen::Index i = 0; i < n; ++i) {
          acc += d2[i];
          if (u < acc) {
            pick = i;
            break;
          }
        }
      }
      centres.push_back(pick);
      d2 = d2.cwiseMin((x_.rowwise() - x_.row(pick)).rowwise().squaredNorm());
    }
    Mixture mix;
    mix.weights = Eigen::VectorXd::Constant(k, 1.0 / k);
    for (int c = 0; c < k; ++c) {
      mix.means.push_back(x_.row(centres[c]).transpose());
      mix.covs.push_back(data_cov_);
    }
    Eigen::MatrixXd resp = Eigen::MatrixXd::Zero(n, k);
    for (Eigen::Index i = 0; i < n; ++i) {
      int best = 0;
      double best_d2 = std::numeric_limits<double>::infinity();
      for (int c = 0; c < k; ++c) {
        const double dist = (x_.row(i).transpose() - mix.means[c]).squaredNorm();
        if (dist < best_d2) {
          best_d2 = dist;
          best = c;
        }
      }
      resp(i, best) = 1.0;
    }
    m_step(resp, &mix);
    return mix;
  }

  // Responsibilities into resp (N×K); returns the mean log-likelihood.
  double e_step(const Mixture& mix, Eigen::MatrixXd* resp) const {
    const Eigen::Index n = x_.rows(), d = x_.cols();
    const int k = static_cast<int>(mix.weights.size());
    for (int c = 0; c < k; ++c) {
      Eigen::LLT<Eigen::MatrixXd> llt(mix.covs[c]);
      if (llt.info() != Eigen::Success) {
        throw std::runtime_error("EM: a regularised component covariance is not positive definite");
      }
      const Eigen::MatrixXd l = llt.matrixL();
      Eigen::MatrixXd r = (x_.rowwise() - mix.means[c].transpose()).transpose();  // D×N
      l.triangularView<Eigen::Lower>().solveInPlace(r);
      const double log_norm = std::log(mix.weights[c]) - 0.5 * static_cast<double>(d) * kLog2Pi -
                              l.diagonal().array().log().sum();
      resp->col(c) = (log_norm - 0.5 * r.colwise().squaredNorm().array()).transpose();
    }
    double total = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double max = resp->row(i).maxCoeff();
      const double lse = max + std::log((resp->row(i).array() - max).exp().sum());
      total += lse;
      resp->row(i) = (resp->row(i).array() - lse).exp();
    }
    return total / static_cast<double>(n);
  }

  // Weights, means and covariances from resp; returns how many covariances
  // were regularised.
  int m_step(const Eigen::MatrixXd& resp, Mixture* mix) const {
    const Eigen::Index n = x_.rows();
    const int k = static_cast<int>(resp.cols());
    const double min_mass = kMinComponentShare * static_cast<double>(n);
    Eigen::VectorXd mass = resp.colwise().sum().transpose();
    int regularized_count = 0;
    for (int c = 0; c < k; ++c) {
      if (mass[c] < min_mass) {
        mass[c] = min_mass;  // keeps its previous mean and covariance
        continue;
      }
      const Eigen::VectorXd mean = (x_.transpose() * resp.col(c)) / mass[c];
      const RowMatrixXd centered = x_.rowwise() - mean.transpose();
      Eigen::MatrixXd cov =
          (centered.array().colwise() * resp.col(c).array()).matrix().transpose() * centered /
          mass[c];
      cov = 0.5 * (cov + cov.transpose());
      bool raised = false;
      mix->covs[c] = regularized(cov, &raised);
      mix->means[c] = mean;
      regularized_count += raised ? 1 : 0;
    }
    mix->weights = mass / mass.sum();
    return regularized_count;
  }

  const RowMatrixXd& x_;
  const GaussianMixtureFitOptions& options_;
  Eigen::VectorXd data_mean_;
  Eigen::MatrixXd data_cov_;
  double data_floor_ = 0;
};

double bic_of(double mean_log_likelihood, Eigen::Index n, Eigen::Index d, int k) {
  const double params = (k - 1) + k * d + k * d * (d + 1) / 2.0;
  return -2.0 * mean_log_likelihood * static_cast<double>(n) +
         params * std::log(static_cast<double>(n));
}

void fill_report(const EmResult& r, Eigen::Index n, Eigen::Index d, int k, const char* how,
                 GaussianMixtureFitReport* report) {
  report->samples = static_cast<int>(n);
  report->dim = static_cast<int>(d);
  report->components = k;
  report->iterations = r.iterations;
  report->converged = r.converged;
  report->log_likelihood = r.mean_log_likelihood;
  report->bic = bic_of(r.mean_log_likelihood, n, d, k);
  report->regularized_components = r.regularized;
  std::ostringstream msg;
  msg << "mixture of " << k << " Gaussians (" << how << ") over " << d << " dimensions, " << n
      << " samples: " << r.iterations << " EM iterations"
      << (r.converged ? "" : " (iteration limit reached)") << ", mean log-likelihood "
      << r.mean_log_likelihood << ", BIC " << report->bic;
  if (r.regularized > 0) {
    msg << "; " << r.regularized << " component covariance(s) regularised";
  }
  report->message = msg.str();
}

}  // namespace

Mixture fit_fixed(const RowMatrixXd& data, int k, const GaussianMixtureFitOptions& options,
                  GaussianMixtureFitReport* report) {
  check_options(options);
  check_components(k, data.rows());
  const EmFitter fitter(data, options);
  EmResult r = fitter.fit(k);
  if (report != nullptr) {
    *report = GaussianMixtureFitReport();
    fill_report(r, data.rows(), data.cols(), k, "K given", report);
    report->candidate_components = {k};
    report->candidate_bic = {report->bic};
  }
  return std::move(r.mixture);
}

Mixture fit_by_bic(const RowMatrixXd& data, const GaussianMixtureFitOptions& options,
                   GaussianMixtureFitReport* report) {
  check_options(options);
  const Eigen::Index n = data.rows(), d = data.cols();
  const int hi = static_cast<int>(std::min<Eigen::Index>(options.max_components, n));
  if (options.min_components > hi) {
    std::ostringstream msg;
    msg << "z: " << n << " samples cannot fit the smallest candidate of " << options.min_components
        << " components";
    fail(msg);
  }
  const EmFitter fitter(data, options);
  GaussianMixtureFitReport r;
  EmResult best;
  int best_k = -1;
  double best_bic = std::numeric_limits<double>::infinity();
  for (int k = options.min_components; k <= hi; ++k) {
    EmResult fit = fitter.fit(k);
    const double bic = bic_of(fit.mean_log_likelihood, n, d, k);
    r.candidate_components.push_back(k);
    r.candidate_bic.push_back(bic);
    if (bic < best_bic) {
      best_bic = bic;
      best_k = k;
      best = std::move(fit);
    }
  }
  if (report != nullptr) {
    std::ostringstream how;
    how << "K by BIC over " << options.min_components << ".." << hi;
    fill_report(best, n, d, best_k, how.str().c_str(), &r);
    *report = std::move(r);
  }
  return std::move(best.mixture);
}

}  // namespace detail

bool GaussianMixtureFitOptions::is_valid(std::string* why) const {
  std::ostringstream msg;
  if (max_iterations < 1) {
    msg << "max_iterations: expected >= 1, got " << max_iterations;
  } else if (!std::isfinite(tolerance) || tolerance < 0) {
    msg << "tolerance: expected finite and >= 0, got " << tolerance;
  } else if (!std::isfinite(regularization.min_eigenvalue_ratio) ||
             regularization.min_eigenvalue_ratio < 0) {
    msg << "regularization.min_eigenvalue_ratio: expected finite and >= 0, got "
        << regularization.min_eigenvalue_ratio;
  } else if (!std::isfinite(regularization.min_eigenvalue_abs) ||
             regularization.min_eigenvalue_abs <= 0) {
    msg << "regularization.min_eigenvalue_abs: expected finite and > 0, got "
        << regularization.min_eigenvalue_abs;
  } else if (!std::isfinite(min_eigenvalue_data_ratio) || min_eigenvalue_data_ratio < 0) {
    msg << "min_eigenvalue_data_ratio: expected finite and >= 0, got " << min_eigenvalue_data_ratio;
  } else if (min_components < 1 || max_components < min_components ||
             max_components > kMaxMixtureComponents) {
    msg << "min_components, max_components: expected 1 <= min <= max <= " << kMaxMixtureComponents
        << ", got " << min_components << " and " << max_components;
  } else {
    return true;
  }
  if (why != nullptr) *why = msg.str();
  return false;
}

}  // namespace innik
