#include "innik/nn/inn.hpp"

#include "innik/core/random_streams.hpp"

#include <numeric>
#include <sstream>
#include <stdexcept>

#include "innik/core/thread_pool.hpp"
#include "nn/coupling.hpp"

namespace innik {

bool InnConfig::is_valid(std::string* why) const {
  std::ostringstream msg;
  if (dim < 2) {
    msg << "dim: the INN needs at least 2 dimensions, got " << dim;
  } else if (const std::string shape =
                 detail::coupling_problem(blocks, hidden, hidden_layers, clamp);
             !shape.empty()) {
    msg << shape;
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

template <typename T>
Inn<T>::Inn(const InnConfig& config) : config_(config) {
  std::string why;
  if (!config.is_valid(&why)) throw std::invalid_argument(why);
  const int n = config.dim;
  Eigen::Index offset = 0;
  blocks_ = detail::coupling_layouts<CouplingLayout>(n, 0, config.blocks, config.hidden,
                                                     config.hidden_layers, &offset);
  params_ = Vec<T>::Zero(offset);
  Rng rng(stream_seed(config.seed, StreamDomain::kInitialWeights));
  detail::initialize_subnets(blocks_, rng, params_.data());
  // Fixed random permutations (Fisher–Yates) from their own stream.
  Rng perm_rng(stream_seed(config.seed, StreamDomain::kPermutations));
  perms_ = detail::random_permutations(perm_rng, n, config.blocks - 1);
}

template <typename T>
void Inn<T>::set_permutations(std::vector<std::vector<int>> perms) {
  detail::check_permutations(perms, config_.blocks, dim());
  perms_ = std::move(perms);
}

template <typename T>
T Inn<T>::clamp(T s_raw) const {
  return detail::soft_clamp(s_raw, config_.clamp);
}

namespace {

// Threads a pass on batch rows splits into: 1 below kMinRowsPerThread rows
// per thread.
int split_for(const ThreadPool* pool, Eigen::Index batch, Eigen::Index min_rows) {
  if (!pool || pool->size() < 2) return 1;
  return static_cast<int>(std::min<Eigen::Index>(pool->size(), batch / min_rows));
}

// First row of part p of `split` over batch rows.
Eigen::Index split_row(Eigen::Index batch, int split, int p) { return batch * p / split; }

}  // namespace

template <typename T>
void Inn<T>::resize(Workspace& ws, Eigen::Index batch) const {
  const int split = std::max(1, split_for(ws.pool, batch, kMinRowsPerThread));
  if (ws.batch == batch && ws.split == split && ws.dim == config_.dim &&
      ws.blocks_sized == config_.blocks && ws.hidden == config_.hidden &&
      ws.hidden_layers == config_.hidden_layers) {
    return;
  }
  ws.split = split;
  if (split > 1) {
    // The parts hold the passes; this workspace only records the shape.
    ws.parts.resize(split);
    ws.grads.resize(split);
    for (int p = 0; p < split; ++p) {
      ws.parts[p].pool = nullptr;
      resize(ws.parts[p], split_row(batch, split, p + 1) - split_row(batch, split, p));
      if (p > 0) ws.grads[p] = Vec<T>::Zero(num_params());
    }
    ws.batch = batch;
    ws.dim = config_.dim;
    ws.blocks_sized = config_.blocks;
    ws.hidden = config_.hidden;
    ws.hidden_layers = config_.hidden_layers;
    return;
  }
  const int n = dim();
  ws.blocks.resize(blocks_.size());
  for (std::size_t k = 0; k < blocks_.size(); ++k) {
    const CouplingLayout& c = blocks_[k];
    auto& b = ws.blocks[k];
    b.in.resize(batch, n);
    b.out.resize(batch, n);
    b.r1.resize(batch, 2 * c.d2);
    b.r2.resize(batch, 2 * c.d1);
    b.e1.resize(batch, c.d2);
    b.e2.resize(batch, c.d1);
    c.net1.resize(b.c1, batch);
    c.net2.resize(b.c2, batch);
    b.d_a.resize(batch, c.d1);
    b.d_b.resize(batch, c.d2);
    b.d_r.resize(batch, 2 * std::max(c.d1, c.d2));
  }
  ws.d_cur.resize(batch, n);
  ws.d_prev.resize(batch, n);
  ws.batch = batch;
  ws.dim = config_.dim;
  ws.blocks_sized = config_.blocks;
  ws.hidden = config_.hidden;
  ws.hidden_layers = config_.hidden_layers;
}

namespace {

void check_columns(const char* arg, Eigen::Index cols, int n) {
  if (cols != n) {
    throw std::invalid_argument(std::string(arg) + ": expected " + std::to_string(n) +
                                " columns, got " + std::to_string(cols));
  }
}

}  // namespace

template <typename T>
void Inn<T>::forward(const ConstRowMatRef<T>& in, RowMatRef<T> out, Workspace& ws,
                     T* log_det) const {
  check_columns("in", in.cols(), dim());
  const Eigen::Index B = in.rows();
  if (out.rows() != B || out.cols() != dim()) {
    throw std::invalid_argument("out: expected " + std::to_string(B) + "x" + std::to_string(dim()) +
                                ", got " + std::to_string(out.rows()) + "x" +
                                std::to_string(out.cols()));
  }
  resize(ws, B);
  if (ws.split > 1) {
    auto part = [&](int t) {
      if (t >= ws.split) return;
      const Eigen::Index r0 = split_row(B, ws.split, t), rows = split_row(B, ws.split, t + 1) - r0;
      forward_rows(in.middleRows(r0, rows), out.middleRows(r0, rows), ws.parts[t],
                   log_det ? log_det + r0 : nullptr);
    };
    ws.pool->run(part);
    return;
  }
  forward_rows(in, out, ws, log_det);
}

template <typename T>
void Inn<T>::forward_rows(const ConstRowMatRef<T>& in, RowMatRef<T> out, Workspace& ws,
                          T* log_det) const {
  const Eigen::Index B = in.rows();
  const T* p = params_.data();
  auto clamp_fn = [this](T s) { return clamp(s); };
  if (log_det) Eigen::Map<Vec<T>>(log_det, B).setZero();
  for (std::size_t k = 0; k < blocks_.size(); ++k) {
    const CouplingLayout& c = blocks_[k];
    auto& b = ws.blocks[k];
    if (k == 0) {
      b.in = in;
    } else {
      const auto& prev = ws.blocks[k - 1].out;
      const auto& perm = perms_[k - 1];
      for (int i = 0; i < dim(); ++i) b.in.col(i) = prev.col(perm[i]);
    }
    // v1 = u1 ⊙ exp(s2(u2)) + t2(u2)
    c.net2.forward(p, b.in.rightCols(c.d2), b.c2, b.r2);
    b.e2 = b.r2.leftCols(c.d1).unaryExpr(clamp_fn).array().exp();
    b.out.leftCols(c.d1) = b.in.leftCols(c.d1).cwiseProduct(b.e2) + b.r2.rightCols(c.d1);
    // v2 = u2 ⊙ exp(s1(v1)) + t1(v1)
    c.net1.forward(p, b.out.leftCols(c.d1), b.c1, b.r1);
    b.e1 = b.r1.leftCols(c.d2).unaryExpr(clamp_fn).array().exp();
    b.out.rightCols(c.d2) = b.in.rightCols(c.d2).cwiseProduct(b.e1) + b.r1.rightCols(c.d2);
    if (log_det) {
      Eigen::Map<Vec<T>> ld(log_det, B);
      ld += b.r2.leftCols(c.d1).unaryExpr(clamp_fn).rowwise().sum();
      ld += b.r1.leftCols(c.d2).unaryExpr(clamp_fn).rowwise().sum();
    }
  }
  out = ws.blocks.back().out;
}

template <typename T>
void Inn<T>::inverse(const ConstRowMatRef<T>& in, RowMatRef<T> out, Workspace& ws) const {
  check_columns("in", in.cols(), dim());
  const Eigen::Index B = in.rows();
  if (out.rows() != B || out.cols() != dim()) {
    throw std::invalid_argument("out: expected " + std::to_string(B) + "x" + std::to_string(dim()) +
                                ", got " + std::to_string(out.rows()) + "x" +
                                std::to_string(out.cols()));
  }
  resize(ws, B);
  if (ws.split > 1) {
    auto part = [&](int t) {
      if (t >= ws.split) return;
      const Eigen::Index r0 = split_row(B, ws.split, t), rows = split_row(B, ws.split, t + 1) - r0;
      inverse_rows(in.middleRows(r0, rows), out.middleRows(r0, rows), ws.parts[t]);
    };
    ws.pool->run(part);
    return;
  }
  inverse_rows(in, out, ws);
}

template <typename T>
void Inn<T>::inverse_rows(const ConstRowMatRef<T>& in, RowMatRef<T> out, Workspace& ws) const {
  const T* p = params_.data();
  auto neg_clamp_fn = [this](T s) { return -clamp(s); };
  for (int k = static_cast<int>(blocks_.size()) - 1; k >= 0; --k) {
    const CouplingLayout& c = blocks_[k];
    auto& b = ws.blocks[k];
    if (k + 1 == static_cast<int>(blocks_.size())) {
      b.in = in;
    } else {
      // Undo the permutation that followed block k.
      const auto& next = ws.blocks[k + 1].out;
      const auto& perm = perms_[k];
      for (int i = 0; i < dim(); ++i) b.in.col(perm[i]) = next.col(i);
    }
    // u2 = (v2 - t1(v1)) ⊙ exp(-s1(v1))
    c.net1.forward(p, b.in.leftCols(c.d1), b.c1, b.r1);
    b.e1 = b.r1.leftCols(c.d2).unaryExpr(neg_clamp_fn).array().exp();
    b.out.rightCols(c.d2) = (b.in.rightCols(c.d2) - b.r1.rightCols(c.d2)).cwiseProduct(b.e1);
    // u1 = (v1 - t2(u2)) ⊙ exp(-s2(u2))
    c.net2.forward(p, b.out.rightCols(c.d2), b.c2, b.r2);
    b.e2 = b.r2.leftCols(c.d1).unaryExpr(neg_clamp_fn).array().exp();
    b.out.leftCols(c.d1) = (b.in.leftCols(c.d1) - b.r2.rightCols(c.d1)).cwiseProduct(b.e2);
  }
  out = ws.blocks.front().out;
}

template <typename T>
void Inn<T>::backward_forward(const ConstRowMatRef<T>& d_out, const T* d_log_det, Workspace& ws,
                              T* grad, RowMatRef<T>* d_in) const {
  const Eigen::Index B = ws.batch;
  if (d_out.rows() != B || d_out.cols() != dim()) {
    throw std::invalid_argument("d_out: must match the last forward pass's batch");
  }
  if (ws.split > 1) {
    auto part = [&](int t) {
      if (t >= ws.split) return;
      const Eigen::Index r0 = split_row(B, ws.split, t), rows = split_row(B, ws.split, t + 1) - r0;
      // Without d_in the part's own d_prev stands in (never read back).
      RowMatRef<T> d_in_part =
          d_in ? RowMatRef<T>(d_in->middleRows(r0, rows)) : RowMatRef<T>(ws.parts[t].d_prev);
      backward_forward_rows(d_out.middleRows(r0, rows), d_log_det ? d_log_det + r0 : nullptr,
                            ws.parts[t], t == 0 ? grad : ws.grads[t].data(),
                            d_in ? &d_in_part : nullptr);
    };
    ws.pool->run(part);
    reduce_grads(ws, grad);
    return;
  }
  backward_forward_rows(d_out, d_log_det, ws, grad, d_in);
}

template <typename T>
void Inn<T>::backward_forward_rows(const ConstRowMatRef<T>& d_out, const T* d_log_det,
                                   Workspace& ws, T* grad, RowMatRef<T>* d_in) const {
  const Eigen::Index B = ws.batch;
  const T* p = params_.data();
  const T c_clamp = T(config_.clamp);
  // ds/ds_raw of the soft clamp.
  auto dclamp = [c_clamp](T r) { return detail::soft_clamp_slope(r, c_clamp); };
  ws.d_cur = d_out;
  for (int k = static_cast<int>(blocks_.size()) - 1; k >= 0; --k) {
    const CouplingLayout& c = blocks_[k];
    auto& b = ws.blocks[k];
    const int d1 = c.d1, d2 = c.d2;
    auto dv1 = ws.d_cur.leftCols(d1);
    auto dv2 = ws.d_cur.rightCols(d2);
    // v2 = u2 ⊙ e1 + t1, e1 = exp(s1), s1 = clamp(r1_s), net1 input v1.
    auto dr1 = b.d_r.topLeftCorner(B, 2 * d2);
    dr1.leftCols(d2) = dv2.cwiseProduct(b.in.rightCols(d2)).cwiseProduct(b.e1);
    if (d_log_det) {
      dr1.leftCols(d2).colwise() += Eigen::Map<const Vec<T>>(d_log_det, B);
    }
    dr1.leftCols(d2).array() *= b.r1.leftCols(d2).unaryExpr(dclamp).array();
    dr1.rightCols(d2) = dv2;
    RowMatRef<T> dv1_net(b.d_a);
    c.net1.backward(p, b.out.leftCols(d1), b.c1, dr1, grad, &dv1_net);
    dv1 += b.d_a;
    // dL/du2, direct part (before dv2 is overwritten below: they share d_cur).
    b.d_b = dv2.cwiseProduct(b.e1);
    // v1 = u1 ⊙ e2 + t2, net2 input u2.
    auto dr2 = b.d_r.topLeftCorner(B, 2 * d1);
    dr2.leftCols(d1) = dv1.cwiseProduct(b.in.leftCols(d1)).cwiseProduct(b.e2);
    if (d_log_det) {
      dr2.leftCols(d1).colwise() += Eigen::Map<const Vec<T>>(d_log_det, B);
    }
    dr2.leftCols(d1).array() *= b.r2.leftCols(d1).unaryExpr(dclamp).array();
    dr2.rightCols(d1) = dv1;
    ws.d_prev.leftCols(d1) = dv1.cwiseProduct(b.e2);
    ws.d_prev.rightCols(d2) = b.d_b;
    RowMatRef<T> du2_net(b.d_b);
    c.net2.backward(p, b.in.rightCols(d2), b.c2, dr2, grad, &du2_net);
    ws.d_prev.rightCols(d2) += b.d_b;
    if (k > 0) {
      const auto& perm = perms_[k - 1];
      for (int i = 0; i < dim(); ++i) ws.d_cur.col(perm[i]) = ws.d_prev.col(i);
    }
  }
  if (d_in) *d_in = ws.d_prev;
}

template <typename T>
void Inn<T>::backward_inverse(const ConstRowMatRef<T>& d_out, Workspace& ws, T* grad,
                              RowMatRef<T>* d_in) const {
  const Eigen::Index B = ws.batch;
  if (d_out.rows() != B || d_out.cols() != dim()) {
    throw std::invalid_argument("d_out: must match the last inverse pass's batch");
  }
  if (ws.split > 1) {
    auto part = [&](int t) {
      if (t >= ws.split) return;
      const Eigen::Index r0 = split_row(B, ws.split, t), rows = split_row(B, ws.split, t + 1) - r0;
      // Without d_in the part's own d_prev stands in (never read back).
      RowMatRef<T> d_in_part =
          d_in ? RowMatRef<T>(d_in->middleRows(r0, rows)) : RowMatRef<T>(ws.parts[t].d_prev);
      backward_inverse_rows(d_out.middleRows(r0, rows), ws.parts[t],
                            t == 0 ? grad : ws.grads[t].data(), d_in ? &d_in_part : nullptr);
    };
    ws.pool->run(part);
    reduce_grads(ws, grad);
    return;
  }
  backward_inverse_rows(d_out, ws, grad, d_in);
}

template <typename T>
void Inn<T>::backward_inverse_rows(const ConstRowMatRef<T>& d_out, Workspace& ws, T* grad,
                                   RowMatRef<T>* d_in) const {
  const Eigen::Index B = ws.batch;
  const T* p = params_.data();
  const T c_clamp = T(config_.clamp);
  auto dclamp = [c_clamp](T r) { return detail::soft_clamp_slope(r, c_clamp); };
  ws.d_cur = d_out;
  for (std::size_t k = 0; k < blocks_.size(); ++k) {
    const CouplingLayout& c = blocks_[k];
    auto& b = ws.blocks[k];
    const int d1 = c.d1, d2 = c.d2;
    auto du1 = ws.d_cur.leftCols(d1);
    auto du2 = ws.d_cur.rightCols(d2);
    // u1 = (v1 - t2) ⊙ e2, e2 = exp(-s2), net2 input u2.
    auto dr2 = b.d_r.topLeftCorner(B, 2 * d1);
    dr2.rightCols(d1) = -du1.cwiseProduct(b.e2);
    dr2.leftCols(d1) = -du1.cwiseProduct(b.out.leftCols(d1));
    dr2.leftCols(d1).array() *= b.r2.leftCols(d1).unaryExpr(dclamp).array();
    ws.d_prev.leftCols(d1) = du1.cwiseProduct(b.e2);
    RowMatRef<T> du2_net(b.d_b);
    c.net2.backward(p, b.out.rightCols(d2), b.c2, dr2, grad, &du2_net);
    du2 += b.d_b;
    // u2 = (v2 - t1) ⊙ e1, e1 = exp(-s1), net1 input v1.
    auto dr1 = b.d_r.topLeftCorner(B, 2 * d2);
    dr1.rightCols(d2) = -du2.cwiseProduct(b.e1);
    dr1.leftCols(d2) = -du2.cwiseProduct(b.out.rightCols(d2));
    dr1.leftCols(d2).array() *= b.r1.leftCols(d2).unaryExpr(dclamp).array();
    ws.d_prev.rightCols(d2) = du2.cwiseProduct(b.e1);
    RowMatRef<T> dv1_net(b.d_a);
    c.net1.backward(p, b.in.leftCols(d1), b.c1, dr1, grad, &dv1_net);
    ws.d_prev.leftCols(d1) += b.d_a;
    if (k + 1 < blocks_.size()) {
      // v_k[:, perm[i]] = u_{k+1}[:, i]
      const auto& perm = perms_[k];
      for (int i = 0; i < dim(); ++i) ws.d_cur.col(i) = ws.d_prev.col(perm[i]);
    }
  }
  if (d_in) *d_in = ws.d_prev;
}

template <typename T>
void Inn<T>::reduce_grads(Workspace& ws, T* grad) const {
  const Eigen::Index n = num_params();
  // Each thread adds a fixed range of parameters, in part order: the sum
  // does not depend on timing.
  auto part = [&](int t) {
    if (t >= ws.split) return;
    const Eigen::Index i0 = split_row(n, ws.split, t), len = split_row(n, ws.split, t + 1) - i0;
    Eigen::Map<Vec<T>> g(grad + i0, len);
    for (int q = 1; q < ws.split; ++q) {
      auto gq = ws.grads[q].segment(i0, len);
      g += gq;
      gq.setZero();
    }
  };
  ws.pool->run(part);
}

template class Inn<float>;
template class Inn<double>;

}  // namespace innik
