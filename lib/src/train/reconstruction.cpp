#include "innik/train/reconstruction.hpp"

namespace innik {

template <typename T>
double reconstruction_loss(const Inn<T>& inn, const ConstRowMatRef<T>& theta,
                           const ConstRowMatRef<T>& pose, const ConstRowMatRef<T>& latents,
                           double weight, bool into_latents, typename Inn<T>::Workspace& inverse,
                           ReconstructionWorkspace<T>& ws, T* grad) {
  const Eigen::Index B = theta.rows(), n = theta.cols(), m = pose.cols();
  if (ws.in.rows() != B || ws.in.cols() != n) {  // sized once per batch size
    ws.in.resize(B, n);
    ws.out.resize(B, n);
    ws.d_out.resize(B, n);
    ws.d_in.resize(B, n);
  }
  ws.in.leftCols(m) = pose;
  ws.in.rightCols(n - m) = latents;
  inn.inverse(ws.in, ws.out, inverse);
  const T inv_b = T(1) / T(B);
  const auto err = ws.out - theta;
  const double loss = double(err.squaredNorm() * inv_b);
  if (grad) {
    ws.d_out = T(2 * weight) * inv_b * err;
    if (into_latents) {
      RowMatRef<T> d_in(ws.d_in);
      inn.backward_inverse(ws.d_out, inverse, grad, &d_in);
    } else {
      inn.backward_inverse(ws.d_out, inverse, grad, nullptr);
    }
  }
  return loss;
}

template double reconstruction_loss<float>(const Inn<float>&, const ConstRowMatRef<float>&,
                                           const ConstRowMatRef<float>&,
                                           const ConstRowMatRef<float>&, double, bool,
                                           Inn<float>::Workspace&, ReconstructionWorkspace<float>&,
                                           float*);
template double reconstruction_loss<double>(const Inn<double>&, const ConstRowMatRef<double>&,
                                            const ConstRowMatRef<double>&,
                                            const ConstRowMatRef<double>&, double, bool,
                                            Inn<double>::Workspace&,
                                            ReconstructionWorkspace<double>&, double*);

}  // namespace innik
