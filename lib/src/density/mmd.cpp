#include "innik/density/mmd.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace innik {
namespace {

[[noreturn]] void fail(const std::ostringstream& msg) { throw std::invalid_argument(msg.str()); }

void check_args(Eigen::Index n, Eigen::Index m, Eigen::Index d, Eigen::Index dy,
                const std::vector<double>& widths_sq, MmdEstimator est) {
  std::ostringstream msg;
  if (est != MmdEstimator::kBiased && est != MmdEstimator::kUnbiased) {
    msg << "est: unknown estimator value " << static_cast<int>(est);
    fail(msg);
  }
  if (dy != d) {
    msg << "Y: expected " << d << " columns like X, got " << dy;
    fail(msg);
  }
  if (d < 1) {
    msg << "X: expected at least 1 column, got 0";
    fail(msg);
  }
  const Eigen::Index min_rows = est == MmdEstimator::kUnbiased ? 2 : 1;
  const char* why = est == MmdEstimator::kUnbiased ? " for the unbiased estimator" : "";
  if (n < min_rows) {
    msg << "X: expected at least " << min_rows << " rows" << why << ", got " << n;
    fail(msg);
  }
  if (m < min_rows) {
    msg << "Y: expected at least " << min_rows << " rows" << why << ", got " << m;
    fail(msg);
  }
  if (widths_sq.empty()) {
    msg << "widths_sq: expected at least one squared width, got none";
    fail(msg);
  }
  for (std::size_t h = 0; h < widths_sq.size(); ++h) {
    if (!(widths_sq[h] > 0) || !std::isfinite(widths_sq[h])) {
      msg << "widths_sq: expected positive finite values, got widths_sq[" << h
          << "] = " << widths_sq[h];
      fail(msg);
    }
  }
}

template <typename T>
void check_grad_shape(const char* name, const RowMatRef<T>* g, Eigen::Index rows,
                      Eigen::Index cols) {
  if (g == nullptr || (g->rows() == rows && g->cols() == cols)) return;
  std::ostringstream msg;
  msg << name << ": expected " << rows << "×" << cols << ", got " << g->rows() << "×" << g->cols();
  fail(msg);
}

template <typename T>
using RowVec = typename MmdWorkspace<T>::RowVec;

// Turns the Gram matrix G = A Bᵀ held in `k` (rows a_i, columns b_j) into the
// kernel matrix, row by row:
//   r²_ij = max(0, ‖a_i‖² + ‖b_j‖² − 2 G_ij)     (the GEMM trick; exactly 0 on
//                                                  the diagonal when symmetric)
//   k_ij  = Σ_h h² q_h,  q_h = 1 / (h² + r²_ij)
//   w_ij  = ∂k/∂r² = −Σ_h h² q_h²                 (when w is not null)
// With w, also writes its row sums into w_row (when not null) and its column
// sums into w_col (when not null), and zeroes its diagonal when symmetric.
// r_sq and q are scratch rows of k's width. Returns Σ_ij k_ij, accumulated in
// double.
template <typename T>
double kernel_pass(const RowVec<T>& a_sq, const RowVec<T>& b_sq,
                   const std::vector<double>& widths_sq, bool symmetric, Eigen::Ref<RowVec<T>> r_sq,
                   Eigen::Ref<RowVec<T>> q, RowMat<T>& k, RowMat<T>* w, RowVec<T>* w_row,
                   RowVec<T>* w_col) {
  const Eigen::Index rows = k.rows();
  if (w != nullptr && w_col != nullptr) w_col->setZero();
  double total = 0;
  for (Eigen::Index i = 0; i < rows; ++i) {
    auto k_row = k.row(i);
    r_sq.array() = (b_sq.array() + a_sq(i) - T(2) * k_row.array()).max(T(0));
    if (symmetric) r_sq(i) = T(0);
    k_row.setZero();
    if (w != nullptr) {
      auto w_row_i = w->row(i);
      w_row_i.setZero();
      for (const double h2d : widths_sq) {
        const T h2 = static_cast<T>(h2d);
        q.array() = (r_sq.array() + h2).inverse();
        k_row.array() += h2 * q.array();
        w_row_i.array() -= h2 * q.array().square();
      }
      if (symmetric) w_row_i(i) = T(0);
      if (w_row != nullptr) (*w_row)(i) = w_row_i.sum();
      if (w_col != nullptr) *w_col += w_row_i;
    } else {
      for (const double h2d : widths_sq) {
        const T h2 = static_cast<T>(h2d);
        k_row.array() += h2 * (r_sq.array() + h2).inverse();
      }
    }
    total += k_row.template cast<double>().sum();
  }
  return total;
}

}  // namespace

const char* mmd_estimator_name(MmdEstimator est) {
  switch (est) {
    case MmdEstimator::kBiased:
      return "biased";
    case MmdEstimator::kUnbiased:
      return "unbiased";
  }
  return "?";
}

MmdEstimator mmd_estimator_from_name(const std::string& name) {
  if (name == "biased") return MmdEstimator::kBiased;
  if (name == "unbiased") return MmdEstimator::kUnbiased;
  throw std::invalid_argument("estimator: unknown '" + name + "' (expected biased or unbiased)");
}

// Value: with S_xx = Σ k(x_i,x_j) over the pairs the estimator counts (all
// n², or the n(n−1) with i ≠ j), likewise S_yy, and S_xy over all nm pairs,
//   MMD² = c_xx S_xx + c_yy S_yy − 2 c_xy S_xy,
// c_xx = 1/n² or 1/(n(n−1)), c_yy = 1/m² or 1/(m(m−1)), c_xy = 1/(nm).
// The diagonal terms are k(a, a) = number of widths, so the U-statistic's sums
// are the full sums minus n·(#widths) and m·(#widths).
//
// Gradient (Ardizzone et al. back-propagate through autograd; this is the
// same derivative written out): per width ∂k/∂a = −2h²(a − b)/(h² + r²)², i.e.
// ∂k/∂a = 2 w (a − b) with the weight w = ∂k/∂r² = −Σ_h h²/(h² + r²)² < 0.
// With the weight matrices W^xx, W^yy, W^xy of all pairs,
//   ∂/∂x_i Σ_jl k(x_j, x_l) = 2 Σ_j W^xx_ij · 2(x_i − x_j)   (x_i sits in row i
//                                                             and column i)
//   ∂/∂x_i Σ_jl k(x_j, y_l) = Σ_l W^xy_il · 2(x_i − y_l)
// which as matrix products (diag(v) scales the rows by v) is
//   dX = 4 c_xx (diag(W^xx 1) X − W^xx X) − 4 c_xy (diag(W^xy 1) X − W^xy Y)
//   dY = 4 c_yy (diag(W^yy 1) Y − W^yy Y) − 4 c_xy (diag(W^xyᵀ 1) Y − W^xyᵀ X)
// so the cost is two GEMMs per gradient, O((n + m)·(n + m)·d), like the value.
// The diagonals of W^xx, W^yy are set to 0: those pairs contribute
// x_i − x_i = 0 under either estimator.
//
// Accuracy: the kernel is translation invariant, so X and Y are first shifted
// by the mean μ of X ∪ Y. That keeps ‖a‖² + ‖b‖² − 2a·b (rounding error
// ~eps·(‖a‖² + ‖b‖²)) from cancelling catastrophically for samples far from
// the origin. The gradient formulas hold unchanged for the shifted samples:
// diag(W 1)(X − 1μᵀ) − W(Y − 1μᵀ) = diag(W 1) X − W Y. Kernel sums are
// accumulated in double for float too.
template <typename T>
T mmd2(const ConstRowMatRef<NoDeduce<T>>& X, const ConstRowMatRef<NoDeduce<T>>& Y,
       const std::vector<double>& widths_sq, MmdEstimator est, MmdWorkspace<T>& ws,
       RowMatRef<NoDeduce<T>>* d_X, RowMatRef<NoDeduce<T>>* d_Y) {
  const Eigen::Index n = X.rows(), m = Y.rows(), d = X.cols();
  check_args(n, m, d, Y.cols(), widths_sq, est);
  check_grad_shape<T>("d_X", d_X, n, d);
  check_grad_shape<T>("d_Y", d_Y, m, d);
  const bool unbiased = est == MmdEstimator::kUnbiased;
  const bool grad = d_X != nullptr || d_Y != nullptr;

  // Shifted copies (so d_X/d_Y may alias X/Y) and their squared row norms.
  ws.shift.resize(d);
  ws.shift = (X.colwise().sum() + Y.colwise().sum()) / static_cast<T>(n + m);
  ws.xc.resize(n, d);
  ws.yc.resize(m, d);
  ws.xc = X.rowwise() - ws.shift;
  ws.yc = Y.rowwise() - ws.shift;
  ws.x_sq.resize(n);
  ws.y_sq.resize(m);
  ws.x_sq = ws.xc.rowwise().squaredNorm().transpose();
  ws.y_sq = ws.yc.rowwise().squaredNorm().transpose();
  ws.r_sq.resize(std::max(n, m));
  ws.q.resize(std::max(n, m));

  ws.kxx.resize(n, n);
  ws.kyy.resize(m, m);
  ws.kxy.resize(n, m);
  if (grad) {
    ws.wxx.resize(n, n);
    ws.wyy.resize(m, m);
    ws.wxy.resize(n, m);
    ws.w_row_xx.resize(n);
    ws.w_row_yy.resize(m);
    ws.w_row_xy.resize(n);
    ws.w_col_xy.resize(m);
  }

  ws.kxx.noalias() = ws.xc * ws.xc.transpose();
  ws.kyy.noalias() = ws.yc * ws.yc.transpose();
  ws.kxy.noalias() = ws.xc * ws.yc.transpose();
  double s_xx = kernel_pass<T>(ws.x_sq, ws.x_sq, widths_sq, true, ws.r_sq.head(n), ws.q.head(n),
                               ws.kxx, grad ? &ws.wxx : nullptr, &ws.w_row_xx, nullptr);
  double s_yy = kernel_pass<T>(ws.y_sq, ws.y_sq, widths_sq, true, ws.r_sq.head(m), ws.q.head(m),
                               ws.kyy, grad ? &ws.wyy : nullptr, &ws.w_row_yy, nullptr);
  const double s_xy =
      kernel_pass<T>(ws.x_sq, ws.y_sq, widths_sq, false, ws.r_sq.head(m), ws.q.head(m), ws.kxy,
                     grad ? &ws.wxy : nullptr, &ws.w_row_xy, &ws.w_col_xy);

  const double dn = static_cast<double>(n), dm = static_cast<double>(m);
  const double num_widths = static_cast<double>(widths_sq.size());
  double c_xx, c_yy;
  if (unbiased) {
    s_xx -= dn * num_widths;
    s_yy -= dm * num_widths;
    c_xx = 1.0 / (dn * (dn - 1));
    c_yy = 1.0 / (dm * (dm - 1));
  } else {
    c_xx = 1.0 / (dn * dn);
    c_yy = 1.0 / (dm * dm);
  }
  const double c_xy = 1.0 / (dn * dm);
  const double value = c_xx * s_xx + c_yy * s_yy - 2 * c_xy * s_xy;

  // Row scalings of the gradients, diag(·) above, written over the row sums.
  if (d_X != nullptr) {
    RowMatRef<T>& dx = *d_X;
    ws.w_row_xx = static_cast<T>(4 * c_xx) * ws.w_row_xx - static_cast<T>(4 * c_xy) * ws.w_row_xy;
    dx.noalias() = static_cast<T>(-4 * c_xx) * (ws.wxx * ws.xc);
    dx.noalias() += static_cast<T>(4 * c_xy) * (ws.wxy * ws.yc);
    dx.array() += ws.xc.array().colwise() * ws.w_row_xx.transpose().array();
  }
  if (d_Y != nullptr) {
    RowMatRef<T>& dy = *d_Y;
    ws.w_row_yy = static_cast<T>(4 * c_yy) * ws.w_row_yy - static_cast<T>(4 * c_xy) * ws.w_col_xy;
    dy.noalias() = static_cast<T>(-4 * c_yy) * (ws.wyy * ws.yc);
    dy.noalias() += static_cast<T>(4 * c_xy) * (ws.wxy.transpose() * ws.xc);
    dy.array() += ws.yc.array().colwise() * ws.w_row_yy.transpose().array();
  }
  return static_cast<T>(value);
}

double mmd2(const RowMatrixXd& X, const RowMatrixXd& Y, const std::vector<double>& widths_sq,
            MmdEstimator est) {
  MmdWorkspace<double> ws;
  return mmd2<double>(X, Y, widths_sq, est, ws);
}

template float mmd2<float>(const ConstRowMatRef<float>&, const ConstRowMatRef<float>&,
                           const std::vector<double>&, MmdEstimator, MmdWorkspace<float>&,
                           RowMatRef<float>*, RowMatRef<float>*);
template double mmd2<double>(const ConstRowMatRef<double>&, const ConstRowMatRef<double>&,
                             const std::vector<double>&, MmdEstimator, MmdWorkspace<double>&,
                             RowMatRef<double>*, RowMatRef<double>*);

}  // namespace innik
