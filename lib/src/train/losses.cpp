#include "innik/train/losses.hpp"

#include <stdexcept>
#include <string>

namespace innik {
namespace {

// The cycle term's stack buffers: joints (the INN's width) and pose values
// (a spatial arm's 9 pose features fit: robot/feature_view.hpp).
constexpr int kCycleMaxJoints = 64, kCycleMaxPose = 16;

}  // namespace

// Over 80 lines: the loss terms and their backward pass in one pass over the batch.
template <typename T>
LossParts expost_loss(const Inn<T>& inn, const ConstRowMatRef<T>& theta,
                      const ConstRowMatRef<T>& pose, const ExPostLossWeights& w,
                      ExPostLossWorkspace<T>& ws, T* grad, const Robot* robot) {
  const Eigen::Index B = theta.rows();
  const int n = inn.dim(), m = static_cast<int>(pose.cols()), d = n - m;
  if (theta.cols() != n || pose.rows() != B || m < 1 || m >= n) {
    throw std::invalid_argument("theta/pose: expected B×" + std::to_string(n) +
                                " joints and B×m poses with 0 < m < " + std::to_string(n));
  }
  if (w.cycle != 0.0 && (!robot || robot->dof() != n || robot->pose_dim() != m)) {
    throw std::invalid_argument("robot: the cycle loss needs the INN's robot");
  }
  if (w.cycle != 0.0 && (n > kCycleMaxJoints || m > kCycleMaxPose)) {
    throw std::invalid_argument("robot: the cycle loss supports up to " +
                                std::to_string(kCycleMaxJoints) + " joints and " +
                                std::to_string(kCycleMaxPose) + " pose values");
  }
  if (ws.out.rows() != B) {
    ws.cycle_in.resize(B, n);
    ws.cycle_out.resize(B, n);
    ws.d_cycle.resize(B, n);
    ws.d_cycle_in.resize(B, n);
    ws.out.resize(B, n);
    ws.d_out.resize(B, n);
    ws.log_det.resize(B);
    ws.d_log_det.resize(B);
  }
  const bool want_ld = w.log_det != 0.0;
  inn.forward(theta, ws.out, ws.forward, want_ld ? ws.log_det.data() : nullptr);
  const T inv_b = T(1) / T(B);
  LossParts parts;
  const auto err_x = ws.out.leftCols(m) - pose;
  parts.supervised = double(err_x.squaredNorm() * inv_b);
  parts.latent = double(ws.out.rightCols(d).squaredNorm() * inv_b);
  if (grad) {
    ws.d_out.leftCols(m) = T(2 * w.supervised) * inv_b * err_x;
    ws.d_out.rightCols(d) = T(2 * w.latent) * inv_b * ws.out.rightCols(d);
  }
  if (w.reconstruction != 0.0) {
    parts.reconstruction = reconstruction_loss<T>(
        inn, theta, pose, ws.out.rightCols(d), w.reconstruction, true, ws.inverse, ws.recon, grad);
    if (grad) ws.d_out.rightCols(d) += ws.recon.d_in.rightCols(d);
  }
  if (want_ld) {
    parts.log_det = double(ws.log_det.squaredNorm() * inv_b);
    ws.d_log_det = T(2 * w.log_det) * inv_b * ws.log_det;
  }
  if (w.cycle != 0.0) {
    // Borrow the next sample's latents: z_σ(i), σ(i) = i + 1 mod B.
    ws.cycle_in.leftCols(m) = pose;
    ws.cycle_in.topRightCorner(B - 1, d) = ws.out.bottomRightCorner(B - 1, d);
    ws.cycle_in.bottomRightCorner(1, d) = ws.out.topRightCorner(1, d);
    inn.inverse(ws.cycle_in, ws.cycle_out, ws.cycle);
    double sum = 0;
    double theta_d[kCycleMaxJoints], pose_d[kCycleMaxPose], J[kCycleMaxPose * kCycleMaxJoints];
    for (Eigen::Index i = 0; i < B; ++i) {
      for (int j = 0; j < n; ++j) theta_d[j] = double(ws.cycle_out(i, j));
      robot->evaluate(theta_d, pose_d, grad ? J : nullptr);
      for (int c = 0; c < m; ++c) {
        pose_d[c] -= double(pose(i, c));
        sum += pose_d[c] * pose_d[c];
      }
      if (grad) {
        // d/dθ' ‖f(θ') − x‖² / B = 2 Jᵀ (f(θ') − x) / B
        for (int j = 0; j < n; ++j) {
          double g = 0;
          for (int c = 0; c < m; ++c) g += J[c * n + j] * pose_d[c];
          ws.d_cycle(i, j) = T(2 * w.cycle * g / double(B));
        }
      }
    }
    parts.cycle = sum / double(B);
    if (grad && w.cycle_through_latents) {
      // Row i borrowed row σ(i)'s latents: their gradient goes back there.
      RowMatRef<T> d_in(ws.d_cycle_in);
      inn.backward_inverse(ws.d_cycle, ws.cycle, grad, &d_in);
      ws.d_out.bottomRightCorner(B - 1, d) += ws.d_cycle_in.topRightCorner(B - 1, d);
      ws.d_out.topRightCorner(1, d) += ws.d_cycle_in.bottomRightCorner(1, d);
    } else if (grad) {
      inn.backward_inverse(ws.d_cycle, ws.cycle, grad, nullptr);
    }
  }
  parts.total = w.supervised * parts.supervised + w.latent * parts.latent +
                w.reconstruction * parts.reconstruction + w.log_det * parts.log_det +
                w.cycle * parts.cycle;
  if (grad) {
    inn.backward_forward(ws.d_out, want_ld ? ws.d_log_det.data() : nullptr, ws.forward, grad,
                         nullptr);
  }
  return parts;
}

template LossParts expost_loss<float>(const Inn<float>&, const ConstRowMatRef<float>&,
                                      const ConstRowMatRef<float>&, const ExPostLossWeights&,
                                      ExPostLossWorkspace<float>&, float*, const Robot*);
template LossParts expost_loss<double>(const Inn<double>&, const ConstRowMatRef<double>&,
                                       const ConstRowMatRef<double>&, const ExPostLossWeights&,
                                       ExPostLossWorkspace<double>&, double*, const Robot*);

}  // namespace innik
