#include "innik/nn/conditional_inn.hpp"

#include <numeric>
#include <sstream>
#include <stdexcept>

#include "innik/core/random_streams.hpp"
#include "nn/coupling.hpp"

namespace innik {

bool ConditionalInnConfig::is_valid(std::string* why) const {
  std::ostringstream msg;
  if (dof < 1) {
    msg << "dof: must be >= 1, got " << dof;
  } else if (dim < 2 || dim < dof || dim > 1024) {
    msg << "dim: must be in [max(2, dof), 1024], got " << dim << " (dof " << dof << ")";
  } else if (cond_dim < 1 || cond_dim > 1024) {
    msg << "cond_dim: must be in [1, 1024], got " << cond_dim;
  } else if (softflow && cond_dim < 2) {
    msg << "cond_dim: softflow needs the pose features and the noise level, got " << cond_dim;
  } else if (const std::string shape =
                 detail::coupling_problem(blocks, hidden, hidden_layers, clamp);
             !shape.empty()) {
    msg << shape;
  } else if (!(pad_std > 0) || !std::isfinite(pad_std)) {
    msg << "pad_std: must be finite and > 0, got " << pad_std;
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

int conditional_width(int dof) { return std::max(4, dof + dof % 2); }

template <typename T>
ConditionalInn<T>::ConditionalInn(const ConditionalInnConfig& config) : config_(config) {
  std::string why;
  if (!config.is_valid(&why)) throw std::invalid_argument(why);
  const int n = config.dim, c = config.cond_dim;
  Eigen::Index offset = 0;
  blocks_ = detail::coupling_layouts<ConditionalCouplingLayout>(n, c, config.blocks, config.hidden,
                                                                config.hidden_layers, &offset);
  params_ = Vec<T>::Zero(offset);
  Rng rng(stream_seed(config.seed, StreamDomain::kInitialWeights));
  detail::initialize_subnets(blocks_, rng, params_.data());
  Rng perm_rng(stream_seed(config.seed, StreamDomain::kPermutations));
  perms_ = detail::random_permutations(perm_rng, n, config.blocks - 1);
  cond_mean_ = Eigen::VectorXd::Zero(c);
  cond_std_ = Eigen::VectorXd::Ones(c);
}

template <typename T>
void ConditionalInn<T>::set_permutations(std::vector<std::vector<int>> perms) {
  detail::check_permutations(perms, config_.blocks, dim());
  perms_ = std::move(perms);
}

template <typename T>
void ConditionalInn<T>::set_normalization(const Eigen::VectorXd& mean, const Eigen::VectorXd& std) {
  if (mean.size() != cond_dim() || std.size() != cond_dim()) {
    throw std::invalid_argument("normalization: mean and std need " + std::to_string(cond_dim()) +
                                " entries");
  }
  if (!mean.allFinite() || !std.allFinite() || !(std.array() > 0).all()) {
    throw std::invalid_argument("normalization: mean must be finite and std finite and > 0");
  }
  cond_mean_ = mean;
  cond_std_ = std;
}

template <typename T>
T ConditionalInn<T>::clamp(T s_raw) const {
  return detail::soft_clamp(s_raw, config_.clamp);
}

template <typename T>
T ConditionalInn<T>::dclamp(T s_raw) const {
  return detail::soft_clamp_slope(s_raw, T(config_.clamp));
}

template <typename T>
void ConditionalInn<T>::resize(Workspace& ws, Eigen::Index batch) const {
  const std::vector<int> shape{config_.dim, config_.cond_dim, config_.blocks, config_.hidden,
                               config_.hidden_layers};
  if (ws.batch == batch && ws.shape == shape) return;
  const int n = dim(), c = cond_dim();
  ws.blocks.resize(blocks_.size());
  for (std::size_t k = 0; k < blocks_.size(); ++k) {
    const ConditionalCouplingLayout& l = blocks_[k];
    auto& b = ws.blocks[k];
    b.in.resize(batch, n);
    b.out.resize(batch, n);
    b.x1.resize(batch, l.d1 + c);
    b.x2.resize(batch, l.d2 + c);
    b.r1.resize(batch, 2 * l.d2);
    b.r2.resize(batch, 2 * l.d1);
    b.e1.resize(batch, l.d2);
    b.e2.resize(batch, l.d1);
    l.net1.resize(b.c1, batch);
    l.net2.resize(b.c2, batch);
    b.dx1.resize(batch, l.d1 + c);
    b.dx2.resize(batch, l.d2 + c);
    b.d_r.resize(batch, 2 * std::max(l.d1, l.d2));
  }
  ws.d_cur.resize(batch, n);
  ws.d_prev.resize(batch, n);
  ws.batch = batch;
  ws.shape = shape;
}

template <typename T>
void ConditionalInn<T>::check_batch(const char* arg, const ConstRowMatRef<T>& m, int cols,
                                    Eigen::Index rows) const {
  if (m.cols() != cols || (rows >= 0 && m.rows() != rows)) {
    throw std::invalid_argument(std::string(arg) + ": expected " +
                                (rows >= 0 ? std::to_string(rows) : std::string("B")) + "x" +
                                std::to_string(cols) + ", got " + std::to_string(m.rows()) + "x" +
                                std::to_string(m.cols()));
  }
}

template <typename T>
void ConditionalInn<T>::forward(const ConstRowMatRef<T>& theta, const ConstRowMatRef<T>& cond,
                                RowMatRef<T> z, Workspace& ws, T* log_det) const {
  check_batch("theta", theta, dim(), -1);
  const Eigen::Index B = theta.rows();
  check_batch("cond", cond, cond_dim(), B);
  check_batch("z", z, dim(), B);
  resize(ws, B);
  const T* p = params_.data();
  auto clamp_fn = [this](T s) { return clamp(s); };
  if (log_det) Eigen::Map<Vec<T>>(log_det, B).setZero();
  for (std::size_t k = 0; k < blocks_.size(); ++k) {
    const ConditionalCouplingLayout& l = blocks_[k];
    auto& b = ws.blocks[k];
    if (k == 0) {
      b.in = theta;
    } else {
      const auto& prev = ws.blocks[k - 1].out;
      for (int i = 0; i < dim(); ++i) b.in.col(i) = prev.col(perms_[k - 1][i]);
    }
    // v1 = u1 ⊙ exp(s2([u2, c])) + t2([u2, c])
    b.x2.leftCols(l.d2) = b.in.rightCols(l.d2);
    b.x2.rightCols(cond_dim()) = cond;
    l.net2.forward(p, b.x2, b.c2, b.r2);
    b.e2 = b.r2.leftCols(l.d1).unaryExpr(clamp_fn).array().exp();
    b.out.leftCols(l.d1) = b.in.leftCols(l.d1).cwiseProduct(b.e2) + b.r2.rightCols(l.d1);
    // v2 = u2 ⊙ exp(s1([v1, c])) + t1([v1, c])
    b.x1.leftCols(l.d1) = b.out.leftCols(l.d1);
    b.x1.rightCols(cond_dim()) = cond;
    l.net1.forward(p, b.x1, b.c1, b.r1);
    b.e1 = b.r1.leftCols(l.d2).unaryExpr(clamp_fn).array().exp();
    b.out.rightCols(l.d2) = b.in.rightCols(l.d2).cwiseProduct(b.e1) + b.r1.rightCols(l.d2);
    if (log_det) {
      Eigen::Map<Vec<T>> ld(log_det, B);
      ld += b.r2.leftCols(l.d1).unaryExpr(clamp_fn).rowwise().sum();
      ld += b.r1.leftCols(l.d2).unaryExpr(clamp_fn).rowwise().sum();
    }
  }
  z = ws.blocks.back().out;
}

template <typename T>
void ConditionalInn<T>::inverse(const ConstRowMatRef<T>& z, const ConstRowMatRef<T>& cond,
                                RowMatRef<T> theta, Workspace& ws) const {
  check_batch("z", z, dim(), -1);
  const Eigen::Index B = z.rows();
  check_batch("cond", cond, cond_dim(), B);
  check_batch("theta", theta, dim(), B);
  resize(ws, B);
  const T* p = params_.data();
  auto neg_clamp_fn = [this](T s) { return -clamp(s); };
  for (int k = static_cast<int>(blocks_.size()) - 1; k >= 0; --k) {
    const ConditionalCouplingLayout& l = blocks_[k];
    auto& b = ws.blocks[k];
    if (k + 1 == static_cast<int>(blocks_.size())) {
      b.in = z;
    } else {
      const auto& next = ws.blocks[k + 1].out;
      for (int i = 0; i < dim(); ++i) b.in.col(perms_[k][i]) = next.col(i);
    }
    // u2 = (v2 - t1([v1, c])) ⊙ exp(-s1([v1, c]))
    b.x1.leftCols(l.d1) = b.in.leftCols(l.d1);
    b.x1.rightCols(cond_dim()) = cond;
    l.net1.forward(p, b.x1, b.c1, b.r1);
    b.e1 = b.r1.leftCols(l.d2).unaryExpr(neg_clamp_fn).array().exp();
    b.out.rightCols(l.d2) = (b.in.rightCols(l.d2) - b.r1.rightCols(l.d2)).cwiseProduct(b.e1);
    // u1 = (v1 - t2([u2, c])) ⊙ exp(-s2([u2, c]))
    b.x2.leftCols(l.d2) = b.out.rightCols(l.d2);
    b.x2.rightCols(cond_dim()) = cond;
    l.net2.forward(p, b.x2, b.c2, b.r2);
    b.e2 = b.r2.leftCols(l.d1).unaryExpr(neg_clamp_fn).array().exp();
    b.out.leftCols(l.d1) = (b.in.leftCols(l.d1) - b.r2.rightCols(l.d1)).cwiseProduct(b.e2);
  }
  theta = ws.blocks.front().out;
}

template <typename T>
void ConditionalInn<T>::backward_forward(const ConstRowMatRef<T>& d_z, const T* d_log_det,
                                         Workspace& ws, T* grad, RowMatRef<T>* d_theta,
                                         RowMatRef<T>* d_cond) const {
  const Eigen::Index B = ws.batch;
  check_batch("d_z", d_z, dim(), B);
  const T* p = params_.data();
  const int c = cond_dim();
  auto dclamp_fn = [this](T r) { return dclamp(r); };
  if (d_cond) d_cond->setZero();
  ws.d_cur = d_z;
  for (int k = static_cast<int>(blocks_.size()) - 1; k >= 0; --k) {
    const ConditionalCouplingLayout& l = blocks_[k];
    auto& b = ws.blocks[k];
    const int d1 = l.d1, d2 = l.d2;
    auto dv1 = ws.d_cur.leftCols(d1);
    auto dv2 = ws.d_cur.rightCols(d2);
    // v2 = u2 ⊙ e1 + t1, net1 input [v1, c].
    auto dr1 = b.d_r.topLeftCorner(B, 2 * d2);
    dr1.leftCols(d2) = dv2.cwiseProduct(b.in.rightCols(d2)).cwiseProduct(b.e1);
    if (d_log_det) dr1.leftCols(d2).colwise() += Eigen::Map<const Vec<T>>(d_log_det, B);
    dr1.leftCols(d2).array() *= b.r1.leftCols(d2).unaryExpr(dclamp_fn).array();
    dr1.rightCols(d2) = dv2;
    RowMatRef<T> dx1(b.dx1);
    l.net1.backward(p, b.x1, b.c1, dr1, grad, &dx1);
    dv1 += b.dx1.leftCols(d1);
    if (d_cond) *d_cond += b.dx1.rightCols(c);
    ws.d_prev.rightCols(d2) = dv2.cwiseProduct(b.e1);
    // v1 = u1 ⊙ e2 + t2, net2 input [u2, c].
    auto dr2 = b.d_r.topLeftCorner(B, 2 * d1);
    dr2.leftCols(d1) = dv1.cwiseProduct(b.in.leftCols(d1)).cwiseProduct(b.e2);
    if (d_log_det) dr2.leftCols(d1).colwise() += Eigen::Map<const Vec<T>>(d_log_det, B);
    dr2.leftCols(d1).array() *= b.r2.leftCols(d1).unaryExpr(dclamp_fn).array();
    dr2.rightCols(d1) = dv1;
    ws.d_prev.leftCols(d1) = dv1.cwiseProduct(b.e2);
    RowMatRef<T> dx2(b.dx2);
    l.net2.backward(p, b.x2, b.c2, dr2, grad, &dx2);
    ws.d_prev.rightCols(d2) += b.dx2.leftCols(d2);
    if (d_cond) *d_cond += b.dx2.rightCols(c);
    if (k > 0) {
      for (int i = 0; i < dim(); ++i) ws.d_cur.col(perms_[k - 1][i]) = ws.d_prev.col(i);
    }
  }
  if (d_theta) *d_theta = ws.d_prev;
}

template <typename T>
void ConditionalInn<T>::backward_inverse(const ConstRowMatRef<T>& d_theta, Workspace& ws, T* grad,
                                         RowMatRef<T>* d_z, RowMatRef<T>* d_cond) const {
  const Eigen::Index B = ws.batch;
  check_batch("d_theta", d_theta, dim(), B);
  const T* p = params_.data();
  const int c = cond_dim();
  auto dclamp_fn = [this](T r) { return dclamp(r); };
  if (d_cond) d_cond->setZero();
  ws.d_cur = d_theta;
  for (std::size_t k = 0; k < blocks_.size(); ++k) {
    const ConditionalCouplingLayout& l = blocks_[k];
    auto& b = ws.blocks[k];
    const int d1 = l.d1, d2 = l.d2;
    auto du1 = ws.d_cur.leftCols(d1);
    auto du2 = ws.d_cur.rightCols(d2);
    // u1 = (v1 - t2) ⊙ e2, e2 = exp(-s2), net2 input [u2, c].
    auto dr2 = b.d_r.topLeftCorner(B, 2 * d1);
    dr2.rightCols(d1) = -du1.cwiseProduct(b.e2);
    dr2.leftCols(d1) = -du1.cwiseProduct(b.out.leftCols(d1));
    dr2.leftCols(d1).array() *= b.r2.leftCols(d1).unaryExpr(dclamp_fn).array();
    ws.d_prev.leftCols(d1) = du1.cwiseProduct(b.e2);
    RowMatRef<T> dx2(b.dx2);
    l.net2.backward(p, b.x2, b.c2, dr2, grad, &dx2);
    du2 += b.dx2.leftCols(d2);
    if (d_cond) *d_cond += b.dx2.rightCols(c);
    // u2 = (v2 - t1) ⊙ e1, e1 = exp(-s1), net1 input [v1, c].
    auto dr1 = b.d_r.topLeftCorner(B, 2 * d2);
    dr1.rightCols(d2) = -du2.cwiseProduct(b.e1);
    dr1.leftCols(d2) = -du2.cwiseProduct(b.out.rightCols(d2));
    dr1.leftCols(d2).array() *= b.r1.leftCols(d2).unaryExpr(dclamp_fn).array();
    ws.d_prev.rightCols(d2) = du2.cwiseProduct(b.e1);
    RowMatRef<T> dx1(b.dx1);
    l.net1.backward(p, b.x1, b.c1, dr1, grad, &dx1);
    ws.d_prev.leftCols(d1) += b.dx1.leftCols(d1);
    if (d_cond) *d_cond += b.dx1.rightCols(c);
    if (k + 1 < blocks_.size()) {
      for (int i = 0; i < dim(); ++i) ws.d_cur.col(i) = ws.d_prev.col(perms_[k][i]);
    }
  }
  if (d_z) *d_z = ws.d_prev;
}

template class ConditionalInn<float>;
template class ConditionalInn<double>;

}  // namespace innik
