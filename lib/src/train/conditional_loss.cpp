#include "innik/train/conditional_loss.hpp"

#include <stdexcept>

namespace innik {

template <typename T>
ConditionalLossParts conditional_nll(const ConditionalInn<T>& net, const ConstRowMatRef<T>& theta,
                                     const ConstRowMatRef<T>& cond, ConditionalLossWorkspace<T>& ws,
                                     T* grad) {
  const Eigen::Index B = theta.rows();
  if (B < 1) throw std::invalid_argument("theta: the batch is empty");
  ws.z.resize(B, net.dim());
  ws.log_det.resize(B);
  net.forward(theta, cond, ws.z, ws.net, ws.log_det.data());
  ConditionalLossParts parts;
  // Accumulated in double: float sums of 10^3 terms lose digits the
  // validation curve needs.
  parts.latent = 0.5 * ws.z.template cast<double>().squaredNorm() / double(B);
  parts.log_det = ws.log_det.template cast<double>().sum() / double(B);
  parts.total = parts.latent - parts.log_det;
  if (grad) {
    ws.d_z = ws.z / T(B);
    ws.d_log_det = Vec<T>::Constant(B, T(-1) / T(B));
    net.backward_forward(ws.d_z, ws.d_log_det.data(), ws.net, grad, nullptr, nullptr);
  }
  return parts;
}

template ConditionalLossParts conditional_nll<float>(const ConditionalInn<float>&,
                                                     const ConstRowMatRef<float>&,
                                                     const ConstRowMatRef<float>&,
                                                     ConditionalLossWorkspace<float>&, float*);
template ConditionalLossParts conditional_nll<double>(const ConditionalInn<double>&,
                                                      const ConstRowMatRef<double>&,
                                                      const ConstRowMatRef<double>&,
                                                      ConditionalLossWorkspace<double>&, double*);

}  // namespace innik
