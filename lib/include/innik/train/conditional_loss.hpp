// The conditional INN's loss: negative log-likelihood of θ given the pose
// features, under z = g(θ; c) ~ N(0, I):
//   NLL = ½‖z‖² − log|det ∂z/∂θ|   per sample (the constant dim/2·log 2π
// left out), averaged over the batch.
#pragma once

#include "innik/nn/conditional_inn.hpp"

namespace innik {

template <typename T>
struct ConditionalLossWorkspace {
  RowMat<T> z, d_z;
  Vec<T> log_det, d_log_det;
  typename ConditionalInn<T>::Workspace net;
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
