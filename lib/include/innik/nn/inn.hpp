// The invertible network: RealNVP affine coupling blocks (paper Sec. 3) with
// fixed permutations between consecutive blocks.
//
// Forward maps joint angles θ (B×n) to [x, z] (B×n): the first pose_dim
// outputs model the pose, the rest are latents. Inverse maps [x, z] back.
// Both directions back-propagate (bidirectional training needs the inverse).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "innik/nn/nn.hpp"

namespace innik {

class ThreadPool;

struct InnConfig {
  int dim = 4;            // n: input and output size (the robot's dof)
  int blocks = 6;         // coupling blocks (paper: 6)
  int hidden = 512;       // units per hidden layer of each subnet (paper: 512)
  int hidden_layers = 2;  // hidden layers per subnet (paper: 2)
  // Soft clamp of the log-scale s: s = c·(2/π)·atan(s_raw / c), as in FrEIA's
  // coupling blocks (Ardizzone et al.), keeps exp(s) within e^{±c}.
  double clamp = 2.0;
  std::uint64_t seed = 0;  // initial weights and permutations

  bool is_valid(std::string* why) const;
};

// One affine coupling block, exactly as the paper writes it:
//   v1 = u1 ⊙ exp(s2(u2)) + t2(u2),   v2 = u2 ⊙ exp(s1(v1)) + t1(v1),
// u1 the first floor(n/2) entries, u2 the remaining ceil(n/2). Subnet 2 maps
// u2 to [s2_raw, t2] (2·floor(n/2) outputs), subnet 1 maps v1 to
// [s1_raw, t1] (2·ceil(n/2) outputs).
struct CouplingLayout {
  int d1 = 0, d2 = 0;
  Mlp net1, net2;
};

template <typename T>
class Inn {
 public:
  // Draws the initial weights (last subnet layers zero: every block starts
  // as the identity) and the permutations from config.seed. Throws
  // std::invalid_argument when the config is invalid.
  explicit Inn(const InnConfig& config);

  const InnConfig& config() const { return config_; }
  int dim() const { return config_.dim; }
  Eigen::Index num_params() const { return params_.size(); }
  Vec<T>& params() { return params_; }
  const Vec<T>& params() const { return params_; }
  // permutations()[k] follows block k: out[:, i] = in[:, perm[i]].
  const std::vector<std::vector<int>>& permutations() const { return perms_; }
  // Replaces the permutations (loading a model); each must be a permutation
  // of 0..n-1, there must be blocks-1 of them.
  void set_permutations(std::vector<std::vector<int>> perms);
  const std::vector<CouplingLayout>& layout() const { return blocks_; }

  // What backward needs from one pass, and scratch, for one batch size.
  // One Workspace per thread; sized by resize(), which allocates only when
  // the batch size changes.
  //
  // Data-parallel passes: with a pool of P > 1 threads and a batch of at
  // least kMinRowsPerThread·P rows, every pass splits the batch into P
  // fixed row ranges, one per thread, each with its own sub-workspace; the
  // backward passes add the threads' parameter gradients in a fixed order.
  // Results depend on the batch and P only (not on timing), and differ from
  // the one-thread ones by float rounding. The pool must outlive its use.
  struct Workspace {
    ThreadPool* pool = nullptr;
    struct Block {
      RowMat<T> in, out;  // block input and output (before permuting)
      RowMat<T> r1, r2;   // subnet outputs [s_raw, t]
      RowMat<T> e1, e2;   // exp(±s), sign per direction
      MlpCache<T> c1, c2;
      RowMat<T> d_a, d_b, d_r;  // backward scratch
    };
    std::vector<Block> blocks;
    RowMat<T> d_cur, d_prev;  // gradient flowing between blocks
    Eigen::Index batch = -1;
    // The network shape it was sized for: a workspace handed to another
    // network is resized, never used with the wrong layout.
    int dim = -1, blocks_sized = -1, hidden = -1, hidden_layers = -1;
    // Data-parallel state: parts[p] holds rows [split_row(p), split_row(p+1));
    // grads[p] (p >= 1) collects part p's parameter gradient, zero between
    // passes (part 0 adds to the caller's directly).
    int split = 1;
    std::vector<Workspace> parts;
    std::vector<Vec<T>> grads;
  };
  static constexpr Eigen::Index kMinRowsPerThread = 64;
  void resize(Workspace& ws, Eigen::Index batch) const;

  // out = g(in), both B×n. When log_det is not null it receives
  // log|det ∂g/∂in| per row (B). Keeps what backward_forward needs in ws.
  void forward(const ConstRowMatRef<T>& in, RowMatRef<T> out, Workspace& ws,
               T* log_det = nullptr) const;
  // out = g⁻¹(in), both B×n. Keeps what backward_inverse needs in ws.
  void inverse(const ConstRowMatRef<T>& in, RowMatRef<T> out, Workspace& ws) const;

  // Back-propagates through the last forward() on ws: given dL/d out (B×n)
  // and optionally dL/d log_det (B values), accumulates dL/d params into
  // grad (num_params) and, when d_in is not null, writes dL/d in (B×n).
  void backward_forward(const ConstRowMatRef<T>& d_out, const T* d_log_det, Workspace& ws, T* grad,
                        RowMatRef<T>* d_in) const;
  // The same through the last inverse() on ws.
  void backward_inverse(const ConstRowMatRef<T>& d_out, Workspace& ws, T* grad,
                        RowMatRef<T>* d_in) const;

  // This network with its parameters converted to scalar U.
  template <typename U>
  Inn<U> cast() const {
    Inn<U> other(config_);
    other.params() = params_.template cast<U>();
    other.set_permutations(perms_);
    return other;
  }

 private:
  // The passes on one workspace's rows, arguments already checked.
  void forward_rows(const ConstRowMatRef<T>& in, RowMatRef<T> out, Workspace& ws, T* log_det) const;
  void inverse_rows(const ConstRowMatRef<T>& in, RowMatRef<T> out, Workspace& ws) const;
  void backward_forward_rows(const ConstRowMatRef<T>& d_out, const T* d_log_det, Workspace& ws,
                             T* grad, RowMatRef<T>* d_in) const;
  void backward_inverse_rows(const ConstRowMatRef<T>& d_out, Workspace& ws, T* grad,
                             RowMatRef<T>* d_in) const;
  // grad += the parts' gradients (parts 1.., in order), which are zeroed.
  void reduce_grads(Workspace& ws, T* grad) const;
  T clamp(T s_raw) const;
  InnConfig config_;
  std::vector<CouplingLayout> blocks_;
  std::vector<std::vector<int>> perms_;
  Vec<T> params_;
};

extern template class Inn<float>;
extern template class Inn<double>;

}  // namespace innik
