// Latent densities: what the INN's latent code z is drawn from when the
// network is run backwards (pose, z) -> θ.
//
// The paper (Sec. 3, Step 2, "ex-post density estimation") trains the INN
// without a density constraint on z and afterwards fits a full-covariance
// Gaussian q(z) to the latent codes of the training set; inverse kinematics
// then samples z ~ q. StandardNormal is the density the bidirectionally
// trained baseline (Ardizzone et al. 2019) assumes; ConditionalGaussian is an
// extension that fits a joint Gaussian over [pose, z] and samples z | pose.
//
// Batches are matrices of row vectors: k latent vectors of dimension d are
// k×d. Densities are immutable after construction, so one instance may be
// shared between threads (each thread with its own Rng).
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

#include "innik/core/matrix.hpp"
#include "innik/core/random.hpp"

namespace innik {

// kGaussianMixture and kConditionalGaussianMixture are the EM-fitted
// mixtures of gaussian_mixture.hpp.
enum class DensityKind {
  kStandardNormal,
  kGaussian,
  kConditionalGaussian,
  kGaussianMixture,
  kConditionalGaussianMixture,
};

// "standard-normal", "gaussian", "conditional-gaussian", "gmm" or
// "conditional-gmm". Throws
// std::invalid_argument naming "kind" for a value outside the enum.
const char* density_kind_name(DensityKind kind);
// Inverse of density_kind_name. Throws std::invalid_argument naming "name"
// and listing the valid names when name is none of them.
DensityKind density_kind_from_name(const std::string& name);

// Density of the latent vector z (dimension d). Conditional densities also
// take the target pose x (dimension m = pose_dim()).
class LatentDensity {
 public:
  virtual ~LatentDensity() = default;

  virtual DensityKind kind() const = 0;
  // Latent dimension d (>= 1).
  virtual int dim() const = 0;
  // Pose dimension m the density is conditioned on; 0 when not conditional.
  virtual int pose_dim() const { return 0; }
  bool conditional() const { return pose_dim() > 0; }

  // Hot path: k >= 0 draws into out, row-major k×d (k*d doubles, allocated
  // by the caller; k == 0 writes nothing). pose: pose_dim() values for a
  // conditional density, ignored (may be nullptr) otherwise; its values are
  // not checked. Never allocates for marginal densities. Throws
  // std::invalid_argument naming "k", "out" or "pose" when k < 0, out is null
  // with k > 0, or a conditional density gets a null pose.
  virtual void sample(Rng& rng, int k, const double* pose, double* out) const = 0;
  // Checked convenience: k >= 1 draws as a k×d matrix. pose must hold
  // exactly pose_dim() finite values (empty for marginal densities).
  // Throws std::invalid_argument naming "k" or "pose" otherwise.
  RowMatrixXd sample(Rng& rng, int k, const Eigen::VectorXd& pose = Eigen::VectorXd()) const;

  // Natural log of the density at z (d values); conditional densities give
  // log p(z | pose) with pose (pose_dim() values), others ignore pose.
  // Throws std::invalid_argument naming "z" or "pose" for a null pointer
  // that is needed.
  virtual double log_prob(const double* z, const double* pose) const = 0;

  // A deep copy that samples and evaluates identically.
  virtual std::unique_ptr<LatentDensity> clone() const = 0;
};

// N(0, I) in d dimensions.
class StandardNormal final : public LatentDensity {
 public:
  // dim >= 1; otherwise throws std::invalid_argument naming "dim".
  explicit StandardNormal(int dim);

  DensityKind kind() const override { return DensityKind::kStandardNormal; }
  int dim() const override { return dim_; }
  using LatentDensity::sample;
  void sample(Rng& rng, int k, const double* pose, double* out) const override;
  double log_prob(const double* z, const double* pose) const override;
  std::unique_ptr<LatentDensity> clone() const override;

 private:
  int dim_;
};

struct GaussianFitOptions {
  // Collapsed or redundant latent dimensions make the fitted covariance
  // (near-)singular, but sampling and log_prob need its Cholesky factor:
  // eigenvalues below max(min_eigenvalue_ratio * largest eigenvalue,
  // min_eigenvalue_abs) are raised to that floor. Ratio >= 0 and abs > 0,
  // both finite.
  double min_eigenvalue_ratio = 1e-9;
  double min_eigenvalue_abs = 1e-12;
};

// What a fit saw. Eigenvalues are those of the sample covariance before
// regularisation (the joint covariance for ConditionalGaussian).
struct GaussianFitReport {
  int samples = -1;
  bool regularized = false;
  double min_eigenvalue = -1, max_eigenvalue = -1;
  // One line: the eigenvalue range, or the smallest eigenvalue and the floor
  // used when the covariance was regularised.
  std::string message;
};

// Full-covariance Gaussian N(mean, covariance): the paper's ex-post density
// (Sec. 3, Step 2).
class Gaussian final : public LatentDensity {
 public:
  // mean: d >= 1 finite values; covariance: d×d, finite, symmetric to a
  // relative tolerance of 1e-9 of its largest entry (then symmetrised) and
  // positive definite. Throws std::invalid_argument naming "mean" or
  // "covariance" otherwise.
  Gaussian(Eigen::VectorXd mean, Eigen::MatrixXd covariance);

  // Maximum-likelihood mean and unbiased (N-1) covariance of the N >= 2 rows
  // of z (N×d, d >= 1, all finite), regularised as GaussianFitOptions says.
  // report, when not null, is filled in. Throws std::invalid_argument naming
  // "z" or "options" for bad input.
  static Gaussian fit(const RowMatrixXd& z,
                      const GaussianFitOptions& options = GaussianFitOptions(),
                      GaussianFitReport* report = nullptr);

  DensityKind kind() const override { return DensityKind::kGaussian; }
  int dim() const override { return static_cast<int>(mean_.size()); }
  using LatentDensity::sample;
  // mean + L ε with ε ~ N(0, I) and L the cached Cholesky factor; written
  // straight into out, no allocation.
  void sample(Rng& rng, int k, const double* pose, double* out) const override;
  // No allocation for d <= 64.
  double log_prob(const double* z, const double* pose) const override;
  std::unique_ptr<LatentDensity> clone() const override;

  // d values.
  const Eigen::VectorXd& mean() const { return mean_; }
  // d×d, exactly symmetric.
  const Eigen::MatrixXd& covariance() const { return cov_; }
  // Lower-triangular L (d×d) with L Lᵀ = covariance().
  const Eigen::MatrixXd& cholesky_l() const { return l_; }

 private:
  Eigen::VectorXd mean_;
  Eigen::MatrixXd cov_, l_;
  // -d/2 log 2π - Σ log L_ii, so log_prob needs only the quadratic form.
  double log_norm_ = 0;
};

// Joint Gaussian over [x, z] (pose first, then latent) fitted to (pose,
// latent) pairs and sampled as z | x:
//   mean  mean_z + S_zx S_xx⁻¹ (x - mean_x),
//   cov   S_zz - S_zx S_xx⁻¹ S_xz.
// The gain S_zx S_xx⁻¹ and the Cholesky factor of the conditional
// covariance are computed once, at construction.
class ConditionalGaussian final : public LatentDensity {
 public:
  // pose_dim m >= 1; joint_mean: m + d values with d >= 1, finite;
  // joint_covariance: (m+d)×(m+d), finite, symmetric (relative tolerance
  // 1e-9), positive definite. Throws std::invalid_argument naming
  // "pose_dim", "joint_mean" or "joint_covariance" otherwise.
  ConditionalGaussian(int pose_dim, Eigen::VectorXd joint_mean, Eigen::MatrixXd joint_covariance);

  // Fits the joint Gaussian to the N >= 2 rows of [poses, z] (poses N×m,
  // z N×d, m, d >= 1, all finite) as Gaussian::fit does, regularising the
  // joint covariance. Throws std::invalid_argument naming "poses", "z" or
  // "options" for bad input.
  static ConditionalGaussian fit(const RowMatrixXd& poses, const RowMatrixXd& z,
                                 const GaussianFitOptions& options = GaussianFitOptions(),
                                 GaussianFitReport* report = nullptr);

  DensityKind kind() const override { return DensityKind::kConditionalGaussian; }
  int dim() const override { return d_; }
  int pose_dim() const override { return m_; }
  using LatentDensity::sample;
  // Draws z | pose; no allocation for d <= 64.
  void sample(Rng& rng, int k, const double* pose, double* out) const override;
  // log p(z | pose); no allocation for d <= 64.
  double log_prob(const double* z, const double* pose) const override;
  std::unique_ptr<LatentDensity> clone() const override;

  // m + d values.
  const Eigen::VectorXd& joint_mean() const { return joint_mean_; }
  // (m+d)×(m+d), exactly symmetric.
  const Eigen::MatrixXd& joint_covariance() const { return joint_cov_; }
  // Mean of z given pose (m values; sizes checked, throws
  // std::invalid_argument naming "pose"): d values.
  Eigen::VectorXd conditional_mean(const Eigen::VectorXd& pose) const;
  // Covariance of z given any pose: d×d.
  const Eigen::MatrixXd& conditional_covariance() const { return cond_cov_; }

 private:
  int m_, d_;
  Eigen::VectorXd joint_mean_;
  Eigen::MatrixXd joint_cov_;
  // gain_ = S_zx S_xx⁻¹ (d×m); offset_ = mean_z - gain_ mean_x (d), so the
  // conditional mean is offset_ + gain_ x.
  Eigen::MatrixXd gain_;
  Eigen::VectorXd offset_;
  Eigen::MatrixXd cond_cov_, cond_l_;
  double log_norm_ = 0;
};

}  // namespace innik
