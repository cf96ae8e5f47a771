// The conditional INN's loss: negative log-likelihood of θ given the pose
// features, under z = g(θ; c) ~ N(0, I):
//   NLL = ½‖z‖² − log|det ∂z/∂θ|   per sample (the constant dim/2·log 2π
// left out), averaged over the batch.
//
// The batch is cut into chunks whose boundaries depend on the batch size
// only (conditional_chunks); each chunk's pass runs on one thread of the
// pool, and the chunks' sums and gradients are added in chunk order, so the
// result is the same bit for bit whatever the thread count.
#pragma once

#include <vector>

#include "innik/core/thread_pool.hpp"
#include "innik/nn/conditional_inn.hpp"

namespace innik {

// Chunks a batch of B rows is cut into: a power of two, at most 16, with at
// least 64 rows each (1 below 128 rows); chunk i holds rows
// [B·i/n, B·(i+1)/n). A power of two splits evenly over 1, 2, 4, ... threads.
int conditional_chunks(Eigen::Index batch);

template <typename T>
struct ConditionalLossWorkspace {
  // The threads the chunks are spread over; null: the calling thread only.
  ThreadPool* pool = nullptr;
  // One thread's scratch for one chunk size (chunks are B/n rows rounded
  // down or up, so each thread keeps two and never resizes in steady state).
  struct Scratch {
    RowMat<T> z, d_z;
    Vec<T> log_det, d_log_det;
    typename ConditionalInn<T>::Workspace net;
  };
  std::vector<Scratch> scratch;       // 2 per thread
  std::vector<Vec<T>> chunk_grads;    // chunks 1.. (chunk 0 adds into grad)
  std::vector<double> latent_sums, log_det_sums;  // per chunk
};

struct ConditionalLossParts {
  double total = 0;    // mean NLL
  double latent = 0;   // mean ½‖z‖²
  double log_det = 0;  // mean log|det J|
};

// theta: B × dim (padded), cond: B × cond_dim (normalised). When grad is not
// null, dNLL/d params is added into it (num_params values).
template <typename T>
ConditionalLossParts conditional_nll(const ConditionalInn<T>& net, const ConstRowMatRef<T>& theta,
                                     const ConstRowMatRef<T>& cond, ConditionalLossWorkspace<T>& ws,
                                     T* grad);

extern template ConditionalLossParts conditional_nll<float>(const ConditionalInn<float>&,
                                                            const ConstRowMatRef<float>&,
                                                            const ConstRowMatRef<float>&,
                                                            ConditionalLossWorkspace<float>&,
                                                            float*);
extern template ConditionalLossParts conditional_nll<double>(const ConditionalInn<double>&,
                                                             const ConstRowMatRef<double>&,
                                                             const ConstRowMatRef<double>&,
                                                             ConditionalLossWorkspace<double>&,
                                                             double*);

}  // namespace innik
