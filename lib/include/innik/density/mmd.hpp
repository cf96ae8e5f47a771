// Maximum mean discrepancy (MMD) with multi-scale inverse multiquadric
// kernels, value and gradient: the distribution-matching loss of the
// bidirectional INN training of Ardizzone et al. 2019 ("Analyzing inverse
// problems with invertible neural networks", ICLR; the paper's "INN 1"
// baseline), and a sample-based metric of posterior fidelity.
//
// Kernel, summed over the squared widths h² in `widths_sq`:
//   k(a, b) = Σ_h h² / (h² + ‖a − b‖²)
// (1 at a = b for each width; heavy tails, so the gradient does not vanish for
// far-apart samples the way a narrow Gaussian kernel's does).
//
// For samples X = {x_1..x_n} and Y = {y_1..y_m} of the same dimension d:
//   biased (V-statistic):
//     MMD²_b = 1/n² Σ_ij k(x_i,x_j) + 1/m² Σ_ij k(y_i,y_j)
//              − 2/(nm) Σ_ij k(x_i,y_j)
//   unbiased (U-statistic, Gretton et al. 2012, JMLR 13, Eq. 3):
//     MMD²_u = 1/(n(n−1)) Σ_{i≠j} k(x_i,x_j) + 1/(m(m−1)) Σ_{i≠j} k(y_i,y_j)
//              − 2/(nm) Σ_ij k(x_i,y_j)
// MMD²_u has expectation MMD²(P, Q) (0 when P = Q) and can be negative;
// MMD²_b ≥ 0 but is biased upwards by O(1/n + 1/m). Ardizzone et al.'s code
// takes the mean of XX + YY − 2·XY over the whole matrices, i.e. the biased
// estimator with n = m.
//
// Batches are row-major B×d matrices of row vectors, as everywhere in innik.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "innik/core/matrix.hpp"

namespace innik {

// Squared kernel widths h². The numbers are the ones Ardizzone et al. 2019
// use: kBackwardMmdWidths for the MMD on x (generated vs. prior samples) in
// their toy experiments, kLatentMmdWidths for the latent/forward MMD on
// [y, z] (their `mmd_forw_kernels` (C, α) = (0.2, 2), (1.5, 2), (3.0, 2) in
// inverse_problems_science, C being the h² of a kernel C^α ((C + r²)/α)^−α
// that reduces to this IMQ for α = 1).
// Caveat: in the authors' toy code (MMD_multiscale of the 8-modes notebook)
// 0.05, 0.2, 0.9 are h, not h²: it sums a²/(a² + r²) for a in that list, i.e.
// h² = 0.0025, 0.04, 0.81 (kArdizzoneToyCodeWidths). kBackwardMmdWidths reads
// the numbers as h², as this project specifies, giving broader kernels.
inline const std::vector<double> kBackwardMmdWidths = {0.05, 0.2, 0.9};
inline const std::vector<double> kLatentMmdWidths = {0.2, 1.5, 3.0};
inline const std::vector<double> kArdizzoneToyCodeWidths = {0.05 * 0.05, 0.2 * 0.2, 0.9 * 0.9};

enum class MmdEstimator { kBiased, kUnbiased };

// "biased", "unbiased".
const char* mmd_estimator_name(MmdEstimator est);
// The inverse of mmd_estimator_name; throws std::invalid_argument otherwise.
MmdEstimator mmd_estimator_from_name(const std::string& name);

// Scratch for mmd2 at one (n, m, d); one per thread. Buffers are resized only
// when the sizes change, so repeated calls at a fixed batch size allocate
// nothing. After a call:
//   kxx (n×n), kyy (m×m), kxy (n×m): the kernel matrices k(x_i, x_j) etc.
//     (diagonals included whatever the estimator);
//   wxx, wyy, wxy: ∂k/∂r² = −Σ_h h²/(h² + r²)² at each pair, with zero
//     diagonals (those pairs have a − b = 0 and do not move), filled only
//     when a gradient was requested.
template <typename T>
struct MmdWorkspace {
  using RowVec = Eigen::Matrix<T, 1, Eigen::Dynamic>;
  RowMat<T> kxx, kyy, kxy;
  RowMat<T> wxx, wyy, wxy;
  // Internal: the samples shifted by the mean of X ∪ Y (and the shift), their
  // squared row norms, one row's r² and 1/(h² + r²), and the row/column sums
  // of the w matrices.
  RowMat<T> xc, yc;
  RowVec shift, x_sq, y_sq, r_sq, q;
  RowVec w_row_xx, w_row_yy, w_row_xy, w_col_xy;
};

// MMD² between X (n×d) and Y (m×d) under the kernel above (see the top of the
// file for both estimators). If d_X (n×d) / d_Y (m×d) are not null, writes
// dMMD²/dX, dMMD²/dY into them (overwrites, does not accumulate); they may
// alias X and Y. Throws std::invalid_argument, naming the argument, when the
// column counts differ or are 0, a sample is empty (or has fewer than 2 rows
// for the unbiased estimator), widths_sq is empty or holds a value that is not
// positive and finite, or d_X/d_Y have the wrong shape.
// T is deduced from the workspace, so X and Y may be any expression that
// converts to a row-major Ref (matrices, blocks).
template <typename T>
T mmd2(const ConstRowMatRef<NoDeduce<T>>& X, const ConstRowMatRef<NoDeduce<T>>& Y,
       const std::vector<double>& widths_sq, MmdEstimator est, MmdWorkspace<T>& ws,
       RowMatRef<NoDeduce<T>>* d_X = nullptr, RowMatRef<NoDeduce<T>>* d_Y = nullptr);

// Convenience double version for metrics (e.g. posterior fidelity): a local
// workspace, no gradient. Same checks as above.
double mmd2(const RowMatrixXd& X, const RowMatrixXd& Y, const std::vector<double>& widths_sq,
            MmdEstimator est = MmdEstimator::kUnbiased);

}  // namespace innik
