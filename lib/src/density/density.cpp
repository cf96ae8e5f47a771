#include "innik/density/density.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "density/fit_data.hpp"

namespace innik {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;  // log(2π)

// Stack storage for the usual small latent sizes, heap only beyond, so the
// hot paths stay allocation-free in practice.
class Scratch {
 public:
  explicit Scratch(int n) {
    if (n > kStackSize) heap_.resize(n);
    data_ = n > kStackSize ? heap_.data() : stack_.data();
  }
  double* data() { return data_; }

 private:
  static constexpr int kStackSize = 64;
  std::array<double, kStackSize> stack_;
  std::vector<double> heap_;
  double* data_;
};

[[noreturn]] void fail(const std::ostringstream& msg) { throw std::invalid_argument(msg.str()); }

void check_sample_args(int k, const double* out) {
  if (k < 0) {
    std::ostringstream msg;
    msg << "k: expected >= 0 draws, got " << k;
    fail(msg);
  }
  if (k > 0 && out == nullptr) {
    std::ostringstream msg;
    msg << "out: expected a buffer of k*dim doubles, got nullptr";
    fail(msg);
  }
}

void check_not_null(const double* p, const char* arg, const char* what) {
  if (p == nullptr) {
    std::ostringstream msg;
    msg << arg << ": expected " << what << ", got nullptr";
    fail(msg);
  }
}

// row <- shift + L row for lower-triangular L, in place: going from the last
// entry down, every entry read is still the original ε.
void lower_affine_in_place(const Eigen::MatrixXd& l, const double* shift, int d, double* row) {
  for (int i = d - 1; i >= 0; --i) {
    double acc = shift[i];
    for (int j = 0; j <= i; ++j) acc += l(i, j) * row[j];
    row[i] = acc;
  }
}

// |L⁻¹ r|² by forward substitution; y is d doubles of scratch.
double whitened_norm2(const Eigen::MatrixXd& l, const double* r, int d, double* y) {
  double norm2 = 0;
  for (int i = 0; i < d; ++i) {
    double acc = r[i];
    for (int j = 0; j < i; ++j) acc -= l(i, j) * y[j];
    y[i] = acc / l(i, i);
    norm2 += y[i] * y[i];
  }
  return norm2;
}

void check_vector(const Eigen::VectorXd& v, Eigen::Index n, const char* arg) {
  if (v.size() != n) {
    std::ostringstream msg;
    msg << arg << ": expected " << n << " values, got " << v.size();
    fail(msg);
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) {
      std::ostringstream msg;
      msg << arg << ": expected finite values, entry " << i << " is " << v[i];
      fail(msg);
    }
  }
}

// Checks size, finiteness and symmetry, then returns the symmetrised matrix.
Eigen::MatrixXd checked_symmetric(const Eigen::MatrixXd& c, Eigen::Index n, const char* arg) {
  if (c.rows() != n || c.cols() != n) {
    std::ostringstream msg;
    msg << arg << ": expected a " << n << "x" << n << " matrix, got " << c.rows() << "x"
        << c.cols();
    fail(msg);
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!std::isfinite(c(i, j))) {
        std::ostringstream msg;
        msg << arg << ": expected finite values, entry (" << i << ", " << j << ") is " << c(i, j);
        fail(msg);
      }
    }
  }
  const double scale = c.cwiseAbs().maxCoeff();
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j + 1; i < n; ++i) {
      if (std::abs(c(i, j) - c(j, i)) > 1e-9 * scale) {
        std::ostringstream msg;
        msg << arg << ": expected a symmetric matrix (relative tolerance "
            << "1e-9), entries (" << i << ", " << j << ") = " << c(i, j) << " and (" << j << ", "
            << i << ") = " << c(j, i) << " differ";
        fail(msg);
      }
    }
  }
  return 0.5 * (c + c.transpose());
}

// Lower Cholesky factor of the symmetric c; throws naming arg unless c is
// numerically positive definite.
Eigen::MatrixXd cholesky_or_throw(const Eigen::MatrixXd& c, const char* arg, const char* what) {
  Eigen::LLT<Eigen::MatrixXd> llt(c);
  Eigen::MatrixXd l;
  bool ok = llt.info() == Eigen::Success;
  if (ok) {
    l = llt.matrixL();
    for (Eigen::Index i = 0; i < l.rows(); ++i) {
      ok = ok && std::isfinite(l(i, i)) && l(i, i) > 0;
    }
  }
  if (!ok) {
    std::ostringstream msg;
    msg << arg << ": expected " << what
        << " to be positive definite (Cholesky factorisation failed)";
    fail(msg);
  }
  return l;
}

double log_norm_of(const Eigen::MatrixXd& l) {
  return -0.5 * static_cast<double>(l.rows()) * kLog2Pi - l.diagonal().array().log().sum();
}

void check_options(const GaussianFitOptions& options) {
  if (!std::isfinite(options.min_eigenvalue_ratio) || options.min_eigenvalue_ratio < 0) {
    std::ostringstream msg;
    msg << "options: expected min_eigenvalue_ratio finite and >= 0, got "
        << options.min_eigenvalue_ratio;
    fail(msg);
  }
  if (!std::isfinite(options.min_eigenvalue_abs) || options.min_eigenvalue_abs <= 0) {
    std::ostringstream msg;
    msg << "options: expected min_eigenvalue_abs finite and > 0, got "
        << options.min_eigenvalue_abs;
    fail(msg);
  }
}

struct Moments {
  Eigen::VectorXd mean;
  Eigen::MatrixXd cov;
};

// Sample mean and unbiased covariance of the (checked) rows of data, with
// eigenvalues raised to the floor of GaussianFitOptions.
Moments fit_moments(const RowMatrixXd& data, const GaussianFitOptions& options,
                    GaussianFitReport* report) {
  const Eigen::Index n = data.rows();
  Moments m;
  m.mean = data.colwise().mean().transpose();
  const RowMatrixXd centered = data.rowwise() - m.mean.transpose();
  m.cov = (centered.transpose() * centered) / static_cast<double>(n - 1);
  m.cov = 0.5 * (m.cov + m.cov.transpose());

  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(m.cov);
  if (eig.info() != Eigen::Success) {
    throw std::invalid_argument("z: eigendecomposition of the sample covariance failed");
  }
  const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
  const double lo = lambda[0], hi = lambda[lambda.size() - 1];
  const double floor =
      std::max(options.min_eigenvalue_ratio * std::max(hi, 0.0), options.min_eigenvalue_abs);
  GaussianFitReport r;
  r.samples = static_cast<int>(n);
  r.min_eigenvalue = lo;
  r.max_eigenvalue = hi;
  std::ostringstream msg;
  if (lo < floor) {
    const Eigen::VectorXd clamped = lambda.cwiseMax(floor);
    const Eigen::MatrixXd& v = eig.eigenvectors();
    m.cov = v * clamped.asDiagonal() * v.transpose();
    m.cov = 0.5 * (m.cov + m.cov.transpose());
    const Eigen::Index raised = (lambda.array() < floor).count();
    r.regularized = true;
    msg << "covariance regularized: smallest eigenvalue " << lo << " is below the floor " << floor
        << " (max(min_eigenvalue_ratio * largest eigenvalue " << hi << ", min_eigenvalue_abs)); "
        << raised << " of " << lambda.size() << " eigenvalues raised to the floor";
  } else {
    msg << "covariance fitted from " << n << " samples, eigenvalues in [" << lo << ", " << hi
        << "]";
  }
  r.message = msg.str();
  if (report != nullptr) *report = r;
  return m;
}

}  // namespace

const char* density_kind_name(DensityKind kind) {
  switch (kind) {
    case DensityKind::kStandardNormal:
      return "standard-normal";
    case DensityKind::kGaussian:
      return "gaussian";
    case DensityKind::kConditionalGaussian:
      return "conditional-gaussian";
    case DensityKind::kGaussianMixture:
      return "gmm";
    case DensityKind::kConditionalGaussianMixture:
      return "conditional-gmm";
  }
  std::ostringstream msg;
  msg << "kind: expected a DensityKind enumerator, got " << static_cast<int>(kind);
  fail(msg);
}

DensityKind density_kind_from_name(const std::string& name) {
  for (DensityKind kind :
       {DensityKind::kStandardNormal, DensityKind::kGaussian, DensityKind::kConditionalGaussian,
        DensityKind::kGaussianMixture, DensityKind::kConditionalGaussianMixture}) {
    if (name == density_kind_name(kind)) return kind;
  }
  std::ostringstream msg;
  msg << "name: expected one of standard-normal, gaussian, "
      << "conditional-gaussian, gmm, conditional-gmm; got '" << name << "'";
  fail(msg);
}

RowMatrixXd LatentDensity::sample(Rng& rng, int k, const Eigen::VectorXd& pose) const {
  if (k < 1) {
    std::ostringstream msg;
    msg << "k: expected >= 1 draws, got " << k;
    fail(msg);
  }
  if (conditional()) {
    check_vector(pose, pose_dim(), "pose");
  } else if (pose.size() != 0) {
    std::ostringstream msg;
    msg << "pose: expected no values for a marginal density, got " << pose.size();
    fail(msg);
  }
  RowMatrixXd out(k, dim());
  sample(rng, k, conditional() ? pose.data() : nullptr, out.data());
  return out;
}

// ---------------------------------------------------------------- StandardNormal

StandardNormal::StandardNormal(int dim) : dim_(dim) {
  if (dim < 1) {
    std::ostringstream msg;
    msg << "dim: expected >= 1, got " << dim;
    fail(msg);
  }
}

void StandardNormal::sample(Rng& rng, int k, const double* /*pose*/, double* out) const {
  check_sample_args(k, out);
  const std::size_t n = static_cast<std::size_t>(k) * dim_;
  for (std::size_t i = 0; i < n; ++i) out[i] = rng.normal();
}

double StandardNormal::log_prob(const double* z, const double* /*pose*/) const {
  check_not_null(z, "z", "dim() values");
  double norm2 = 0;
  for (int i = 0; i < dim_; ++i) norm2 += z[i] * z[i];
  return -0.5 * (dim_ * kLog2Pi + norm2);
}

std::unique_ptr<LatentDensity> StandardNormal::clone() const {
  return std::make_unique<StandardNormal>(*this);
}

// ---------------------------------------------------------------- Gaussian

Gaussian::Gaussian(Eigen::VectorXd mean, Eigen::MatrixXd covariance) : mean_(std::move(mean)) {
  if (mean_.size() < 1) {
    throw std::invalid_argument("mean: expected at least 1 value, got 0");
  }
  check_vector(mean_, mean_.size(), "mean");
  cov_ = checked_symmetric(covariance, mean_.size(), "covariance");
  l_ = cholesky_or_throw(cov_, "covariance", "the covariance");
  log_norm_ = log_norm_of(l_);
}

Gaussian Gaussian::fit(const RowMatrixXd& z, const GaussianFitOptions& options,
                       GaussianFitReport* report) {
  check_options(options);
  detail::check_fit_data(z, "z", "to fit a covariance");
  Moments m = fit_moments(z, options, report);
  return Gaussian(std::move(m.mean), std::move(m.cov));
}

void Gaussian::sample(Rng& rng, int k, const double* /*pose*/, double* out) const {
  check_sample_args(k, out);
  const int d = dim();
  for (int r = 0; r < k; ++r) {
    double* row = out + static_cast<std::size_t>(r) * d;
    for (int i = 0; i < d; ++i) row[i] = rng.normal();
    lower_affine_in_place(l_, mean_.data(), d, row);
  }
}

double Gaussian::log_prob(const double* z, const double* /*pose*/) const {
  check_not_null(z, "z", "dim() values");
  const int d = dim();
  Scratch residual(d), y(d);
  for (int i = 0; i < d; ++i) residual.data()[i] = z[i] - mean_[i];
  return log_norm_ - 0.5 * whitened_norm2(l_, residual.data(), d, y.data());
}

std::unique_ptr<LatentDensity> Gaussian::clone() const { return std::make_unique<Gaussian>(*this); }

// ---------------------------------------------------------------- ConditionalGaussian

ConditionalGaussian::ConditionalGaussian(int pose_dim, Eigen::VectorXd joint_mean,
                                         Eigen::MatrixXd joint_covariance)
    : m_(pose_dim), joint_mean_(std::move(joint_mean)) {
  if (pose_dim < 1) {
    std::ostringstream msg;
    msg << "pose_dim: expected >= 1, got " << pose_dim;
    fail(msg);
  }
  if (joint_mean_.size() <= pose_dim) {
    std::ostringstream msg;
    msg << "joint_mean: expected pose_dim + latent dim values with latent "
        << "dim >= 1, i.e. more than " << pose_dim << ", got " << joint_mean_.size();
    fail(msg);
  }
  d_ = static_cast<int>(joint_mean_.size()) - m_;
  check_vector(joint_mean_, joint_mean_.size(), "joint_mean");
  joint_cov_ = checked_symmetric(joint_covariance, joint_mean_.size(), "joint_covariance");
  // The joint must be PD; that also makes S_xx and the Schur complement PD.
  cholesky_or_throw(joint_cov_, "joint_covariance", "the joint covariance");

  const Eigen::MatrixXd s_xx = joint_cov_.topLeftCorner(m_, m_);
  const Eigen::MatrixXd s_xz = joint_cov_.topRightCorner(m_, d_);
  const Eigen::MatrixXd s_zz = joint_cov_.bottomRightCorner(d_, d_);
  Eigen::LLT<Eigen::MatrixXd> llt_xx(s_xx);
  if (llt_xx.info() != Eigen::Success) {
    throw std::invalid_argument(
        "joint_covariance: expected its pose block S_xx to be positive "
        "definite (Cholesky factorisation failed)");
  }
  // S_xx symmetric, so (S_xx⁻¹ S_xz)ᵀ = S_zx S_xx⁻¹.
  gain_ = llt_xx.solve(s_xz).transpose();
  offset_ = joint_mean_.tail(d_) - gain_ * joint_mean_.head(m_);
  cond_cov_ = s_zz - gain_ * s_xz;
  cond_cov_ = 0.5 * (cond_cov_ + cond_cov_.transpose());
  cond_l_ = cholesky_or_throw(cond_cov_, "joint_covariance",
                              "the conditional covariance S_zz - S_zx "
                              "S_xx^-1 S_xz");
  log_norm_ = log_norm_of(cond_l_);
}

ConditionalGaussian ConditionalGaussian::fit(const RowMatrixXd& poses, const RowMatrixXd& z,
                                             const GaussianFitOptions& options,
                                             GaussianFitReport* report) {
  check_options(options);
  detail::check_fit_data(poses, "poses", "to fit a covariance");
  detail::check_fit_data(z, "z", "to fit a covariance");
  if (poses.rows() != z.rows()) {
    std::ostringstream msg;
    msg << "z: expected as many rows as poses (" << poses.rows() << "), got " << z.rows();
    fail(msg);
  }
  RowMatrixXd joint(poses.rows(), poses.cols() + z.cols());
  joint << poses, z;
  Moments m = fit_moments(joint, options, report);
  return ConditionalGaussian(static_cast<int>(poses.cols()), std::move(m.mean), std::move(m.cov));
}

void ConditionalGaussian::sample(Rng& rng, int k, const double* pose, double* out) const {
  check_sample_args(k, out);
  check_not_null(pose, "pose", "pose_dim() values for a conditional density");
  Scratch mu(d_);
  for (int i = 0; i < d_; ++i) {
    double acc = offset_[i];
    for (int j = 0; j < m_; ++j) acc += gain_(i, j) * pose[j];
    mu.data()[i] = acc;
  }
  for (int r = 0; r < k; ++r) {
    double* row = out + static_cast<std::size_t>(r) * d_;
    for (int i = 0; i < d_; ++i) row[i] = rng.normal();
    lower_affine_in_place(cond_l_, mu.data(), d_, row);
  }
}

double ConditionalGaussian::log_prob(const double* z, const double* pose) const {
  check_not_null(z, "z", "dim() values");
  check_not_null(pose, "pose", "pose_dim() values for a conditional density");
  Scratch residual(d_), y(d_);
  for (int i = 0; i < d_; ++i) {
    double acc = z[i] - offset_[i];
    for (int j = 0; j < m_; ++j) acc -= gain_(i, j) * pose[j];
    residual.data()[i] = acc;
  }
  return log_norm_ - 0.5 * whitened_norm2(cond_l_, residual.data(), d_, y.data());
}

std::unique_ptr<LatentDensity> ConditionalGaussian::clone() const {
  return std::make_unique<ConditionalGaussian>(*this);
}

Eigen::VectorXd ConditionalGaussian::conditional_mean(const Eigen::VectorXd& pose) const {
  check_vector(pose, m_, "pose");
  return offset_ + gain_ * pose;
}

namespace detail {

void check_fit_data(const RowMatrixXd& data, const char* arg, const char* purpose) {
  if (data.rows() < 2) {
    std::ostringstream msg;
    msg << arg << ": expected at least 2 rows (samples) " << purpose << ", got " << data.rows();
    throw std::invalid_argument(msg.str());
  }
  if (data.cols() < 1) {
    std::ostringstream msg;
    msg << arg << ": expected at least 1 column, got " << data.cols();
    throw std::invalid_argument(msg.str());
  }
  for (Eigen::Index i = 0; i < data.rows(); ++i) {
    for (Eigen::Index j = 0; j < data.cols(); ++j) {
      if (!std::isfinite(data(i, j))) {
        std::ostringstream msg;
        msg << arg << ": expected finite values, row " << i << " column " << j << " is "
            << data(i, j);
        throw std::invalid_argument(msg.str());
      }
    }
  }
}

}  // namespace detail

}  // namespace innik
