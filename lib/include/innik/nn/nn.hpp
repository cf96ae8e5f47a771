// Dense layers and MLP subnets with batched forward and backward.
//
// Parameters live in one flat vector owned by the caller (the INN); an Mlp
// only records offsets into it, so optimisers see one contiguous buffer.
// Batches are row-major B×features. Everything is templated on the scalar:
// float for training and inference, double for gradient checks.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "innik/core/matrix.hpp"
#include "innik/core/random.hpp"
#include "innik/nn/gemm.hpp"

namespace innik {

// y = x W + b: W is in×out (row-major, at w_offset), b is out (at b_offset).
struct DenseLayout {
  int in = 0, out = 0;
  Eigen::Index w_offset = 0, b_offset = 0;
};

// What backward needs from one Mlp forward pass, sized once per batch size.
template <typename T>
struct MlpCache {
  std::vector<RowMat<T>> act;  // post-ReLU activations of each hidden layer
  RowMat<T> grad_a, grad_b;    // scratch for back-propagated activations
};

// Fully connected net in → hidden (ReLU) ... → out (linear), the coupling
// block's subnet (paper Sec. 4: 2 hidden layers of 512 ReLU units).
class Mlp {
 public:
  Mlp() = default;
  // Lays the layers out in the flat parameter vector from *offset on and
  // advances *offset past them.
  Mlp(int in, int hidden, int hidden_layers, int out, Eigen::Index* offset) {
    int prev = in;
    for (int l = 0; l <= hidden_layers; ++l) {
      const int next = (l == hidden_layers) ? out : hidden;
      DenseLayout d{prev, next, *offset, *offset + Eigen::Index{prev} * next};
      *offset = d.b_offset + next;
      layers_.push_back(d);
      prev = next;
    }
  }

  int in() const { return layers_.front().in; }
  int out() const { return layers_.back().out; }
  const std::vector<DenseLayout>& layers() const { return layers_; }

  // Hidden layers: U(-1/√in, 1/√in) for weights and biases (PyTorch's
  // nn.Linear default, what FrEIA's subnets use). The last layer is zero, so
  // each coupling block starts as the identity.
  template <typename T>
  void initialize(Rng& rng, T* params) const {
    for (std::size_t l = 0; l < layers_.size(); ++l) {
      const DenseLayout& d = layers_[l];
      const double bound = (l + 1 == layers_.size()) ? 0.0 : 1.0 / std::sqrt(double(d.in));
      for (Eigen::Index i = 0; i < Eigen::Index{d.in} * d.out; ++i)
        params[d.w_offset + i] = T(bound * (2 * rng.uniform() - 1));
      for (int i = 0; i < d.out; ++i) params[d.b_offset + i] = T(bound * (2 * rng.uniform() - 1));
    }
  }

  template <typename T>
  void resize(MlpCache<T>& cache, Eigen::Index batch) const {
    cache.act.resize(layers_.size() - 1);
    for (std::size_t l = 0; l + 1 < layers_.size(); ++l) cache.act[l].resize(batch, layers_[l].out);
    Eigen::Index widest = 0;
    for (const auto& d : layers_) widest = std::max<Eigen::Index>(widest, d.out);
    cache.grad_a.resize(batch, widest);
    cache.grad_b.resize(batch, widest);
  }

  // out (B×out) = net(x (B×in)); keeps the activations in cache (resized to
  // B beforehand with resize()). backward() needs the same x again.
  template <typename T>
  void forward(const T* params, const NoDeduce<ConstRowMatRef<T>>& x, MlpCache<T>& cache,
               NoDeduce<RowMatRef<T>> out) const {
    const std::size_t last = layers_.size() - 1;
    for (std::size_t l = 0; l <= last; ++l) {
      const DenseLayout& d = layers_[l];
      const Eigen::Map<const RowMat<T>> W(params + d.w_offset, d.in, d.out);
      const Eigen::Map<const Eigen::Matrix<T, 1, Eigen::Dynamic>> b(params + d.b_offset, d.out);
      RowMatRef<T> y = (l == last) ? out : RowMatRef<T>(cache.act[l]);
      if (l == 0) {
        gemm<T>(false, x, false, W, false, y);
      } else {
        gemm<T>(false, cache.act[l - 1], false, W, false, y);
      }
      y.rowwise() += b;
      if (l != last) y = y.cwiseMax(T(0));
    }
  }

  // Given dL/d out (B×out), accumulates dL/d params into grad and, when d_x
  // is not null, writes dL/dx (B×in). x is the forward pass's input.
  template <typename T>
  void backward(const T* params, const NoDeduce<ConstRowMatRef<T>>& x, MlpCache<T>& cache,
                const NoDeduce<ConstRowMatRef<T>>& d_out, T* grad,
                NoDeduce<RowMatRef<T>>* d_x) const {
    const Eigen::Index B = d_out.rows();
    RowMat<T>* g_cur = &cache.grad_a;   // dL/d(pre-activation), this layer
    RowMat<T>* g_next = &cache.grad_b;  // ... of the layer below
    for (int l = static_cast<int>(layers_.size()) - 1; l >= 0; --l) {
      const DenseLayout& d = layers_[l];
      const Eigen::Map<const RowMat<T>> W(params + d.w_offset, d.in, d.out);
      Eigen::Map<RowMat<T>> dW(grad + d.w_offset, d.in, d.out);
      Eigen::Map<Eigen::Matrix<T, 1, Eigen::Dynamic>> db(grad + d.b_offset, d.out);
      const bool top = (l + 1 == static_cast<int>(layers_.size()));
      const ConstRowMatRef<T> G = top ? d_out : ConstRowMatRef<T>(g_cur->topLeftCorner(B, d.out));
      if (l == 0) {
        gemm<T>(true, x, false, G, true, dW);
      } else {
        gemm<T>(true, cache.act[l - 1], false, G, true, dW);
      }
      db += G.colwise().sum();
      if (l > 0) {
        auto below = g_next->topLeftCorner(B, d.in);
        gemm<T>(false, G, true, W, false, below);
        // ReLU passes the gradient where its output was positive.
        below = (cache.act[l - 1].array() > T(0)).select(below, T(0));
        std::swap(g_cur, g_next);
      } else if (d_x) {
        gemm<T>(false, G, true, W, false, *d_x);
      }
    }
  }

 private:
  std::vector<DenseLayout> layers_;
};

}  // namespace innik
