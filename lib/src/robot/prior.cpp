#include "innik/robot/prior.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace innik {
namespace {

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// Inverse of the standard normal CDF: Acklam's rational approximation
// (relative error < 1.2e-9) refined by one Halley step to near machine
// precision.
double normal_quantile(double p) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double p_low = 0.02425;
  double x;
  if (p < p_low) {
    const double q = std::sqrt(-2 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p <= 1 - p_low) {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  } else {
    const double q = std::sqrt(-2 * std::log(1 - p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  const double e = normal_cdf(x) - p;
  const double u = e * std::sqrt(2 * M_PI) * std::exp(x * x / 2);
  return x - u / (1 + x * u / 2);
}

void check_size(const Eigen::VectorXd& v, Eigen::Index n, const char* arg) {
  if (v.size() != n) {
    std::ostringstream msg;
    msg << arg << ": expected " << n << " values (one per joint), got " << v.size();
    throw std::invalid_argument(msg.str());
  }
}

}  // namespace

JointPrior::JointPrior(Eigen::VectorXd mean, Eigen::VectorXd std)
    : JointPrior(mean, std,
                 Eigen::VectorXd::Constant(mean.size(), -std::numeric_limits<double>::infinity()),
                 Eigen::VectorXd::Constant(mean.size(), std::numeric_limits<double>::infinity())) {}

JointPrior::JointPrior(Eigen::VectorXd mean, Eigen::VectorXd std, Eigen::VectorXd lower,
                       Eigen::VectorXd upper)
    : mean_(std::move(mean)),
      std_(std::move(std)),
      lower_(std::move(lower)),
      upper_(std::move(upper)) {
  validate();
  const Eigen::Index n = mean_.size();
  cdf_lower_.resize(n);
  cdf_upper_.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    has_limits_ = has_limits_ || std::isfinite(lower_[j]) || std::isfinite(upper_[j]);
    cdf_lower_[j] = normal_cdf((lower_[j] - mean_[j]) / std_[j]);
    cdf_upper_[j] = normal_cdf((upper_[j] - mean_[j]) / std_[j]);
    if (cdf_upper_[j] - cdf_lower_[j] < 1e-6) {
      std::ostringstream msg;
      msg << "lower/upper[" << j << "]: the interval [" << lower_[j] << ", " << upper_[j]
          << "] holds less than 1e-6 of the prior N(" << mean_[j] << ", " << std_[j] << "^2)";
      throw std::invalid_argument(msg.str());
    }
  }
}

JointPrior JointPrior::paper(int dof, double std) {
  if (dof < 1) {
    throw std::invalid_argument("dof: must be >= 1, got " + std::to_string(dof));
  }
  return JointPrior(Eigen::VectorXd::Zero(dof), Eigen::VectorXd::Constant(dof, std));
}

std::pair<double, double> uniform_interval(double lower, double upper) {
  const bool lo_finite = std::isfinite(lower), hi_finite = std::isfinite(upper);
  const double lo = lo_finite ? lower : (hi_finite ? upper - 2 * M_PI : -M_PI);
  const double hi = hi_finite ? upper : lo + 2 * M_PI;
  return {lo, hi};
}

void uniform_within_limits(const Robot& robot, Rng& rng, double* theta) {
  const Eigen::VectorXd lower = robot.lower_limits(), upper = robot.upper_limits();
  for (int j = 0; j < robot.dof(); ++j) {
    const auto [lo, hi] = uniform_interval(lower[j], upper[j]);
    theta[j] = uniform_on(lo, hi, rng);
  }
}

JointPrior JointPrior::uniform(Eigen::VectorXd lower, Eigen::VectorXd upper) {
  const Eigen::Index n = lower.size();
  if (n < 1) throw std::invalid_argument("lower: the prior needs >= 1 joint");
  check_size(upper, n, "upper");
  Eigen::VectorXd lo(n), hi(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    if (std::isnan(lower[j]) || std::isnan(upper[j])) {
      throw std::invalid_argument("lower/upper[" + std::to_string(j) + "]: must not be NaN");
    }
    if (!(lower[j] < upper[j])) {
      std::ostringstream msg;
      msg << "lower[" << j << "]: " << lower[j] << " is not below upper[" << j << "] " << upper[j]
          << " (a uniform prior needs an interval)";
      throw std::invalid_argument(msg.str());
    }
    std::tie(lo[j], hi[j]) = uniform_interval(lower[j], upper[j]);
  }
  const Eigen::VectorXd mean = 0.5 * (lo + hi);
  const Eigen::VectorXd std = (hi - lo) / std::sqrt(12.0);
  JointPrior prior(mean, std);  // validates mean and std
  prior.lower_ = std::move(lower);
  prior.upper_ = std::move(upper);
  prior.has_limits_ = (prior.lower_.array().isFinite() || prior.upper_.array().isFinite()).any();
  prior.kind_ = PriorKind::kUniform;
  prior.sample_lower_ = std::move(lo);
  prior.sample_upper_ = std::move(hi);
  return prior;
}

void JointPrior::validate() const {
  const Eigen::Index n = mean_.size();
  if (n < 1) throw std::invalid_argument("mean: the prior needs >= 1 joint");
  check_size(std_, n, "std");
  check_size(lower_, n, "lower");
  check_size(upper_, n, "upper");
  for (Eigen::Index j = 0; j < n; ++j) {
    std::ostringstream msg;
    if (!std::isfinite(mean_[j])) {
      msg << "mean[" << j << "]: must be finite, got " << mean_[j];
    } else if (!std::isfinite(std_[j]) || std_[j] <= 0) {
      msg << "std[" << j << "]: must be finite and > 0, got " << std_[j];
    } else if (std::isnan(lower_[j]) || std::isnan(upper_[j])) {
      msg << "lower/upper[" << j << "]: must not be NaN";
    } else if (lower_[j] > upper_[j]) {
      msg << "lower[" << j << "]: " << lower_[j] << " is above upper[" << j << "] " << upper_[j];
    } else {
      continue;
    }
    throw std::invalid_argument(msg.str());
  }
}

bool JointPrior::within_limits(const double* theta) const {
  for (Eigen::Index j = 0; j < mean_.size(); ++j) {
    if (!(theta[j] >= lower_[j] && theta[j] <= upper_[j])) return false;
  }
  return true;
}

void JointPrior::sample(Rng& rng, double* theta) const {
  if (kind_ == PriorKind::kUniform) {
    for (Eigen::Index j = 0; j < mean_.size(); ++j) {
      theta[j] = uniform_on(sample_lower_[j], sample_upper_[j], rng);
    }
    return;
  }
  for (Eigen::Index j = 0; j < mean_.size(); ++j) {
    if (std::isfinite(lower_[j]) || std::isfinite(upper_[j])) {
      const double p = cdf_lower_[j] + (cdf_upper_[j] - cdf_lower_[j]) *
                                           (0.5 + (1.0 - 1e-15) * (rng.uniform() - 0.5));
      double t = mean_[j] + std_[j] * normal_quantile(p);
      theta[j] = std::min(std::max(t, lower_[j]), upper_[j]);
    } else {
      theta[j] = mean_[j] + std_[j] * rng.normal();
    }
  }
}

JointPrior prior_for(const std::string& kind, const Robot& robot) {
  const bool planar = dynamic_cast<const PlanarChain*>(&robot) != nullptr;
  const std::string chosen = kind.empty() ? (planar ? "gaussian" : "uniform") : kind;
  if (chosen == "uniform") {
    if (planar) throw std::invalid_argument("prior uniform: needs a URDF chain, not a planar arm");
    return JointPrior::uniform(robot.lower_limits(), robot.upper_limits());
  }
  if (chosen != "gaussian") {
    throw std::invalid_argument("prior: unknown '" + chosen + "' (expected uniform or gaussian)");
  }
  const int n = robot.dof();
  if (planar) return JointPrior::paper(n);
  return JointPrior(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Constant(n, 0.5),
                    robot.lower_limits(), robot.upper_limits());
}

JointPrior default_prior(const Robot& robot) { return prior_for("", robot); }

}  // namespace innik
