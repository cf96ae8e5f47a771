// Training losses with their gradients (paper Sec. 3, Step 1).
//
// L = w_s·L_s + w_r·L_r + w_rec·L_rec + w_ld·L_ld, all batch means:
//   L_s   = ‖f(θ) − g_x(θ)‖²   supervised fit of the pose outputs
//   L_r   = ‖g_z(θ)‖²          latent L2 regulariser
//   L_rec = ‖g⁻¹([f(θ), g_z(θ)]) − θ‖²  reconstruction from the true pose,
//           back-propagated through the inverse pass and, via g_z, through
//           the forward pass (our addition; 0 in the paper's recipe)
//   L_ld  = (log|det ∂g/∂θ|)²  keeps the map from collapsing volume (ours;
//           0 in the paper's recipe)
//   L_cyc = ‖f(g⁻¹([f(θ_i), z_σ(i)])) − f(θ_i)‖²  inverse consistency (ours):
//           the latents of other samples of the batch (σ(i) = i+1 mod B, a
//           draw from the empirical marginal of z, which the ex-post density
//           approximates) paired with this sample's pose must invert to a
//           configuration that reaches the pose. Uses the robot's forward
//           kinematics f and its Jacobian. Adam's recipe back-propagates
//           through the inverse pass only (the borrowed latents are held
//           fixed, a stop-gradient); with cycle_through_latents the gradient
//           also flows into z_σ(i) and through the forward pass, giving the
//           exact gradient of the value, which NLopt's line searches need.
// The paper's recipe is w_s = w_r = 1, w_rec = w_ld = w_cyc = 0.
#pragma once

#include "innik/nn/inn.hpp"
#include "innik/train/reconstruction.hpp"
#include "innik/robot/kinematics.hpp"

namespace innik {

struct ExPostLossWeights {
  double supervised = 1.0;
  double latent = 1.0;
  double reconstruction = 0.0;
  double log_det = 0.0;
  double cycle = 0.0;
  // L_cyc's gradient: false holds the borrowed latents fixed (Adam's
  // recipe); true is the exact gradient of the returned loss.
  bool cycle_through_latents = false;
};

struct LossParts {
  double total = 0, supervised = 0, latent = 0, reconstruction = 0, log_det = 0, cycle = 0;
  // Bidirectional training (INN 1): supervised = L_y, latent = L_z (MMD),
  // backward = L_x (MMD), reconstruction = L_rec.
  double backward = 0;
};

// Scratch for one loss evaluation at one batch size; one per thread.
template <typename T>
struct ExPostLossWorkspace {
  typename Inn<T>::Workspace forward, inverse, cycle;
  RowMat<T> out, d_out;
  ReconstructionWorkspace<T> recon;
  RowMat<T> cycle_in, cycle_out, d_cycle, d_cycle_in;
  Vec<T> log_det, d_log_det;
};

// Evaluates the loss on a batch: theta (B×n, rad), pose (B×m) = f(θ). When
// grad is not null, accumulates dL/d params into it (num_params values).
// robot is needed only when weights.cycle > 0 (and must then match the INN).
// Returns the parts; throws std::invalid_argument on size mismatches.
template <typename T>
LossParts expost_loss(const Inn<T>& inn, const ConstRowMatRef<T>& theta,
                      const ConstRowMatRef<T>& pose, const ExPostLossWeights& weights,
                      ExPostLossWorkspace<T>& ws, T* grad, const Robot* robot = nullptr);

}  // namespace innik
