// The conditional INN (issue 16; IKFlow's design, Ardizzone et al.'s cINN):
// an invertible map z = g(θ; c) from (padded) joint angles to latents of the
// same size, conditioned on c, the target pose's features. Trained by
// maximum likelihood (train/conditional_loss.hpp), it samples the posterior
// p(θ | x) as θ = g⁻¹(z; c), z ~ N(0, τ²I): no learned forward kinematics
// and no ex-post density.
//
// The coupling maths are inn.hpp's (affine RealNVP blocks, the same soft
// clamp of the log-scales, fixed permutations between blocks); the only
// difference is that each subnet sees [its half, c] instead of its half.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "innik/nn/nn.hpp"

namespace innik {

struct ConditionalInnConfig {
  int dof = 4;       // the robot's joints: the first dof entries of θ
  int dim = 4;       // network width: dof plus padding (conditional_width)
  int cond_dim = 2;  // conditioning features the subnets see
  // SoftFlow (Kim et al. 2020): the last condition is the training noise
  // level s / s_max (θ perturbed by N(0, s²)); sampling sets it to 0.
  bool softflow = false;
  int blocks = 6;
  int hidden = 128;
  int hidden_layers = 2;
  double clamp = 2.0;  // soft clamp of the log-scales, as InnConfig::clamp
  // Padding entries (dim - dof of them) are N(0, pad_std²) noise in training:
  // zeros would let the NLL grow without bound by collapsing those dims (only
  // the clamp would stop it); a small, fixed noise gives them a proper
  // density. Sampling discards them.
  double pad_std = 0.01;
  std::uint64_t seed = 0;

  bool is_valid(std::string* why) const;
};

// The width for dof joints: even (the coupling splits it in halves) and at
// least 4 (so that each half has 2 entries), as IKFlow pads Panda's 7 to 9.
int conditional_width(int dof);

// Coupling block k: v1 = u1 ⊙ exp(s2([u2, c])) + t2([u2, c]),
//                   v2 = u2 ⊙ exp(s1([v1, c])) + t1([v1, c]).
struct ConditionalCouplingLayout {
  int d1 = 0, d2 = 0;
  Mlp net1, net2;
};

template <typename T>
class ConditionalInn {
 public:
  // Initial weights (every block the identity) and permutations from
  // config.seed. Throws std::invalid_argument for an invalid config.
  explicit ConditionalInn(const ConditionalInnConfig& config);

  const ConditionalInnConfig& config() const { return config_; }
  int dim() const { return config_.dim; }
  int dof() const { return config_.dof; }
  int cond_dim() const { return config_.cond_dim; }
  Eigen::Index num_params() const { return params_.size(); }
  Vec<T>& params() { return params_; }
  const Vec<T>& params() const { return params_; }
  const std::vector<std::vector<int>>& permutations() const { return perms_; }
  void set_permutations(std::vector<std::vector<int>> perms);
  const std::vector<ConditionalCouplingLayout>& layout() const { return blocks_; }

  // Raw conditioning features are normalised as (f - mean) / std before the
  // subnets see them (the training set's statistics, stored with the model).
  const Eigen::VectorXd& cond_mean() const { return cond_mean_; }
  const Eigen::VectorXd& cond_std() const { return cond_std_; }
  // Throws std::invalid_argument unless both have cond_dim entries, finite,
  // std > 0.
  void set_normalization(const Eigen::VectorXd& mean, const Eigen::VectorXd& std);

  struct Workspace {
    struct Block {
      RowMat<T> in, out;  // block input and output (before permuting)
      RowMat<T> x1, x2;   // subnet inputs [v1, c] and [u2, c]
      RowMat<T> r1, r2;   // subnet outputs [s_raw, t]
      RowMat<T> e1, e2;   // exp(±s)
      MlpCache<T> c1, c2;
      RowMat<T> dx1, dx2;  // gradients of the subnet inputs
      RowMat<T> d_r;
    };
    std::vector<Block> blocks;
    RowMat<T> d_cur, d_prev;
    Eigen::Index batch = -1;
    // The shape it was sized for (dim, cond_dim, blocks, hidden, layers):
    // handed to another network it is resized, never misused.
    std::vector<int> shape;
  };
  void resize(Workspace& ws, Eigen::Index batch) const;

  // z = g(θ; c): theta B×dim, cond B×cond_dim (already normalised), z B×dim;
  // log_det (B values) receives log|det ∂z/∂θ| when not null.
  void forward(const ConstRowMatRef<T>& theta, const ConstRowMatRef<T>& cond, RowMatRef<T> z,
               Workspace& ws, T* log_det = nullptr) const;
  // θ = g⁻¹(z; c).
  void inverse(const ConstRowMatRef<T>& z, const ConstRowMatRef<T>& cond, RowMatRef<T> theta,
               Workspace& ws) const;

  // Back-propagation through the last forward()/inverse() on ws: given the
  // gradient of the output (and of log_det), accumulates dL/d params into
  // grad and writes dL/d input and dL/d cond where those are not null.
  void backward_forward(const ConstRowMatRef<T>& d_z, const T* d_log_det, Workspace& ws, T* grad,
                        RowMatRef<T>* d_theta, RowMatRef<T>* d_cond) const;
  void backward_inverse(const ConstRowMatRef<T>& d_theta, Workspace& ws, T* grad, RowMatRef<T>* d_z,
                        RowMatRef<T>* d_cond) const;

  template <typename U>
  ConditionalInn<U> cast() const {
    ConditionalInn<U> other(config_);
    other.params() = params_.template cast<U>();
    other.set_permutations(perms_);
    other.set_normalization(cond_mean_, cond_std_);
    return other;
  }

 private:
  T clamp(T s_raw) const;
  T dclamp(T s_raw) const;
  void check_batch(const char* arg, const ConstRowMatRef<T>& m, int cols, Eigen::Index rows) const;
  ConditionalInnConfig config_;
  std::vector<ConditionalCouplingLayout> blocks_;
  std::vector<std::vector<int>> perms_;
  Vec<T> params_;
  Eigen::VectorXd cond_mean_, cond_std_;
};

extern template class ConditionalInn<float>;
extern template class ConditionalInn<double>;

}  // namespace innik
